"""``python -m rattle``: the package's command line (see :mod:`rattle.cli`)."""

from rattle.cli import main

raise SystemExit(main())
