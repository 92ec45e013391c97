"""``python -m studies`` runs the ``jointdesign`` command line."""

import sys

from .cli import main

sys.exit(main())
