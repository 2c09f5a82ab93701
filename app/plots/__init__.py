"""The time plots beside the canvas, the readouts under them, the scrub bar, and which plots are shown."""
