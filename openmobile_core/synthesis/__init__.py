"""Task synthesis: candidate sources, context C(s), generation, goals, the quality filter, baselines."""
