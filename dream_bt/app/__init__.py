"""The application around the engine: the composition root of dream-bt.

The engine (``dream_bt`` outside this package: the tree formats, nodes, builder, runner, display) knows
nothing of the rooms that use it. This package is the one place that imports every room: the ``dream-bt``
command line (:mod:`dream_bt.app.cli`, and ``run`` in :mod:`dream_bt.app.run`), the configuration that
gathers every room's section (:mod:`dream_bt.app.config`) and the instruction parser
(:mod:`dream_bt.app.instruction`).
"""
