"""Benchmarks that need both the simulator and the memory: `dream-bt bench localizer` (the paper's Table III)."""
