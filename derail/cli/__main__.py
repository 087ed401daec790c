"""``python -m derail.cli``."""

from . import main

main()
