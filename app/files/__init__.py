"""Files a user saves: results CSV, sessions, pictures, frames and animations (GIF, MP4)."""
