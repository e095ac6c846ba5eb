"""Memory benchmark: both presets on one log, side by side (the same as `dream-bt bench memory`).

Usage: .venv/bin/python benchmarks/bench_memory.py [LOG_DIR] [--json OUT]
(e.g. ../shared/data/redkitchen-300; without LOG_DIR a synthetic tour is rendered). See docs/memory.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from memory.bench import main

if __name__ == "__main__":
    sys.exit(main())
