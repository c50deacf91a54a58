"""``python -m jpsd`` is the ``jpsd`` command."""

from ._entry import main

main()
