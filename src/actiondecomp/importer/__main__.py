"""``python -m actiondecomp.importer MANIFEST OUT_BUNDLE [--options-json JSON] [--option K=V ...]``:
the same as ``actiondecomp import`` (`actiondecomp.cli`)."""

import sys

from ..cli import main

sys.exit(main(["import", *sys.argv[1:]]))
