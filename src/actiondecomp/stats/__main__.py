"""``python -m actiondecomp.stats``: the same as ``actiondecomp calibration`` (`calibration_cli`)."""

import sys

from ..cli import main

raise SystemExit(main(["calibration", *sys.argv[1:]]))
