"""``python -m derail.cli``."""

from derail.cli import main

main()
