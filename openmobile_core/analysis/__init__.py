"""The transparency analyses (paper §5.3): benchmark overlap, removal subsets, functionality coverage, statistics."""
