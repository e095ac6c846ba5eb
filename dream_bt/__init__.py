"""dream-bt: a behavior-tree task executive for open-vocabulary mobile manipulation.

The package loads BehaviorTree.CPP v4 trees (XML or YAML) into py_trees, validates them against the node
registry, ticks them with a runner that halts cleanly, and shows them as text or graphviz drawings. That
engine imports none of the rooms (skills, memory, drivers); ``dream_bt.app`` is the application around it
(the ``dream-bt`` command line and the gathered configuration).
"""

__version__ = "0.1.0"
