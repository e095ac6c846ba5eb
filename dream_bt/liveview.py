"""The live view of a running tree in the terminal: the tree with statuses and the current leaf's feedback.

On a terminal the view is redrawn in place after every tick; when the output is not a terminal (a log file,
CI), each status change is one plain line instead. The runner drives it (it is a
:class:`~dream_bt.runner.RunView`); it does not import the runner, only the result it shows.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, TextIO

from dream_bt.clock import Clock
from dream_bt.display import TreeView
from dream_bt.nodes.base import BTNode, Status, status_name
from dream_bt.registry import NodeRegistry

if TYPE_CHECKING:
    from dream_bt.builder import BuiltTree
    from dream_bt.result import RunResult


class LiveView:
    """Show a running tree.

    Args:
        registry: node categories, for drawing.
        stream: where to draw (stdout by default).
        interactive: redraw in place; by default, when ``stream`` is a terminal.
        every: redraw at most every this many ticks on a terminal.
    """

    def __init__(
        self,
        registry: NodeRegistry,
        stream: TextIO | None = None,
        interactive: bool | None = None,
        every: int = 1,
    ) -> None:
        self.stream = stream or sys.stdout
        self.interactive = self.stream.isatty() if interactive is None else interactive
        self.registry = registry
        self.every = max(1, every)
        self._view: TreeView | None = None
        self._clock: Clock | None = None

    def start(self, tree: BuiltTree) -> None:
        """Begin showing ``tree``, before its first tick."""
        self._view = TreeView(tree.library, self.registry, tree.tree_id, expand_subtrees=True)
        self._clock = tree.context.clock

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        """Without a terminal: one line per status change, with robot time and the feedback of a running leaf."""
        if self.interactive:
            return
        feedback = f"  -- {node.feedback_message}" if node.feedback_message and new == Status.RUNNING else ""
        now = self._clock.now() if self._clock is not None else 0.0
        change = f"{status_name(old)} -> {status_name(new)}"
        print(f"t={now:8.2f}s  {node.bt.path}: {change}{feedback}", file=self.stream)

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """On a terminal: redraw the tree after a tick (every ``every`` ticks)."""
        if self._view is None:
            self.start(tree)
        if not self.interactive or tick % self.every:
            return
        assert self._view is not None
        statuses = tree.node_statuses()
        feedback = {n.bt.path: n.feedback_message for n in tree.nodes if n.status == Status.RUNNING}
        text = self._view.text(statuses=statuses, feedback=feedback, show_ports=False)
        self.stream.write(f"\x1b[H\x1b[2Jdream-bt  tick {tick}  t={robot_time:.1f}s\n{text}\n")
        self.stream.flush()

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        """Draw the final state."""
        if self.interactive and self._view is not None:
            self.update(tree, result.robot_time_s, result.ticks)
