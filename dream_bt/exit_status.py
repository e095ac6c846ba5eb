"""The exit statuses of every ``dream-bt`` command, defined once (the README's table is this one).

A cause gives the same status whichever command meets it: a script error is bad input under ``tick`` and
under ``run`` alike, and so is a malformed tree, rule, configuration or scene file.
"""

from __future__ import annotations

from enum import IntEnum


class ExitStatus(IntEnum):
    """What a ``dream-bt`` process returns."""

    #: The command did what it was asked (the task succeeded, the file is valid...).
    SUCCESS = 0
    #: The task did not succeed (the tree failed, ran out of time, or a fault stopped it: a leaf, a driver,
    #: the clock, the event log or the live view raised, or the robot could not be told to stop), or it cannot
    #: run in this installation (leaves declared without behaviour, the ROS 2 backend, a missing room);
    #: also an internal error of dream-bt itself.
    FAILURE = 1
    #: Bad input, reported as ``path:line: what is wrong; what was expected``: a tree, palette, mock-rule,
    #: configuration or scene file, a script in a tree (when it is parsed or when it runs), an instruction
    #: or an option.
    BAD_INPUT = 2
    #: Ctrl-C or SIGTERM: the tree was halted and the robot told to stop.
    INTERRUPTED = 130
