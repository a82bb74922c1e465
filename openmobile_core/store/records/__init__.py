"""Frozen records that the store persists, below every stage that produces them."""
