"""Policy-switching rollout: policies, the monitor, the four strategies, the episode loop, verification."""
