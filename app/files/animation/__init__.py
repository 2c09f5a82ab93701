"""File → Export animation…: a run as a GIF (Pillow) or an MP4 (imageio with imageio-ffmpeg), chosen in a dialog."""
