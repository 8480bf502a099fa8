"""The users' posture models: trained in the simulator, cached by what they were made from."""
