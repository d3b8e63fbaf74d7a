"""``python -m cablebot``: the command line (cablebot/entry.py)."""

from .entry import main

main()
