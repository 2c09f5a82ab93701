"""Tests of sessions: save, load, replay, and the replay command."""
