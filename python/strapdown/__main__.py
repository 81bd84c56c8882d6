"""``python -m strapdown`` runs the ``strapdown`` command."""

from strapdown.cli import main

main()
