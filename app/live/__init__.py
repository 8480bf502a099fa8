"""Watching a run while it runs: the status line and the pybullet window's overlay."""
