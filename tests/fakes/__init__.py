"""Scripted fakes that replace external services in tests (no mocks of the libraries under test)."""
