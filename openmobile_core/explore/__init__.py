"""Exploration: policies that pick the next action and the session loop that records transitions."""
