"""nlswarm_mj."""
