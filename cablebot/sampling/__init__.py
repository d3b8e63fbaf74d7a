"""Studies of many samples through the one path: tolerance analysis (the spread of a shape) and
the workspace (the reachable tips), run on the machinery of ``parallel``."""
