"""The simulated Pioneer 3DX in pybullet: robot, sensors, worlds, people, scenarios."""
