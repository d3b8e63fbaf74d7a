"""``python -m cablebot``: the command line."""

from .cli import main

main()
