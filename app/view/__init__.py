"""The browser view of a recorded run: one self-contained HTML page (`bnet view DIR`)."""
