"""``python -m dream_bt.app ARGS`` is ``dream-bt ARGS``."""

import sys

from dream_bt.app.cli import main

sys.exit(main())
