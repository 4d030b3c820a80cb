"""`python -m origamifab` runs the command line."""

from .cli import main

main()
