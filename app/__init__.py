"""The twolink desktop app (all Qt code)."""
