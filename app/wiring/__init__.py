"""Mapping the IR onto the simulator: worlds, scenarios, clothing, the camera."""
