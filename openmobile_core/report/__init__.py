"""The static HTML report of a run: screens, transition graphs, tasks, trajectories and analysis plots."""
