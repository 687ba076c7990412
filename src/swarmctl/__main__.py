"""``python -m swarmctl`` runs the command line."""

from swarmctl.cli import main

raise SystemExit(main())
