"""The posture detector's evaluation in the simulator (`bnet eval-perception`)."""
