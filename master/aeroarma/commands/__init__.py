"""The `aeroarma` commands: each parses, calls the library and writes its results."""
