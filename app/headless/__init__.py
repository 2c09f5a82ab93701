"""Without Qt: the original's scripting API and its description, the `twolink` command line, checks before Qt loads."""
