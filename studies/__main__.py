"""``python -m studies`` runs the ``jointdesign`` command line."""

import sys

from studies.cli.main import main

sys.exit(main())
