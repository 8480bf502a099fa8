"""Vision: background model, shape and color posture models, detection and tracking."""
