"""Tests of the scripting API app.api and the report examples."""
