"""The main window: wiring, menus, the run display, undo, help, and its entry points (desktop app, scripted runs)."""
