"""The parameter panel: its fields and their settings, the start pose box, and the runs table."""
