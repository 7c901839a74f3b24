"""``python -m actiondecomp``: the ``actiondecomp`` command (`actiondecomp.cli`)."""

import sys

from .cli import main

sys.exit(main())
