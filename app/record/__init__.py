"""Recording a run as it happens, in MCAP (run.mcap), for Foxglove and `bnet view`."""
