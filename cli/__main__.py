"""``python -m nhplan_cli`` runs the ``nhplan`` command."""

import sys

from nhplan_cli.main import main

sys.exit(main())
