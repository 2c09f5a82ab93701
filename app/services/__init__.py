"""What the window's parts share: the one path for user-facing errors, long work with progress, the QTimer frame loop, the QApplication."""
