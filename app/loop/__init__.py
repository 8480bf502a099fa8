"""The closed loop of `bnet run`: simulator, detector and runtime, one tick at a time."""
