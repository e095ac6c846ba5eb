"""The live views of a running tree in the terminal.

`CompactLiveView` (``dream-bt run``'s default): the running branch and the running leaves' feedback, and the last
leaves that ended. `LiveView` (``run --view tree``, ``dream-bt tick``): the whole tree with statuses. On a terminal
each is redrawn in place after a tick; when the output is not a terminal (a log file, CI), each writes plain lines
instead. The runner drives it (it is a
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


class CompactLiveView:
    """The running branch and the running leaves' feedback, not every transition (``dream-bt run``'s default view).

    On a terminal it redraws a few lines in place: the time, the running branch as names from the root
    (``fetch > pickup_with_recovery > approach_and_pick > ... > navigate``), each running leaf's feedback, and the
    last leaves that ended, with what they said. Without a terminal, one line when a leaf starts, when it ends
    (with its feedback: the reason of a failure), and when a running leaf's feedback changes, at most every
    `feedback_every_s` of robot time per leaf.

    Args:
        stream: where to draw (stdout by default).
        interactive: redraw in place; by default, when ``stream`` is a terminal.
        recent: how many ended leaves the terminal view keeps.
        feedback_every_s: the plain view's interval between feedback lines of one running leaf (robot s).
    """

    def __init__(
        self,
        stream: TextIO | None = None,
        interactive: bool | None = None,
        recent: int = 4,
        feedback_every_s: float = 5.0,
    ) -> None:
        self.stream = stream or sys.stdout
        self.interactive = self.stream.isatty() if interactive is None else interactive
        self.recent_size = recent
        self.feedback_every_s = feedback_every_s
        self.recent: list[str] = []
        self._clock: Clock | None = None
        self._said: dict[str, tuple[float, str]] = {}

    @staticmethod
    def _is_leaf(node: BTNode) -> bool:
        return not getattr(node, "children", None)

    def _now(self) -> float:
        return self._clock.now() if self._clock is not None else 0.0

    def start(self, tree: BuiltTree) -> None:
        """Begin showing ``tree``."""
        self._clock = tree.context.clock

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        """A leaf that starts or ends: remembered for the terminal view, one line in the plain one."""
        if not self._is_leaf(node) or new in (Status.INVALID,) or old == new:
            return
        name = node.bt.path.rsplit("/", 1)[-1]
        now = self._now()
        if new in (Status.SUCCESS, Status.FAILURE):
            said = f" -- {node.feedback_message}" if node.feedback_message else ""
            line = f"t={now:7.1f}s  {name} {status_name(new)}{said}"
            self.recent = [*self.recent, line][-self.recent_size :]
            self._said.pop(node.bt.path, None)
            if not self.interactive:
                print(line, file=self.stream)
        elif new == Status.RUNNING and not self.interactive:
            said = f" -- {node.feedback_message}" if node.feedback_message else ""
            print(f"t={now:7.1f}s  {name} started ({node.bt.path}){said}", file=self.stream)
            self._said[node.bt.path] = (now, str(node.feedback_message or ""))

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """After a tick: redraw (terminal), or say the running leaves' new feedback now and then (plain)."""
        if self._clock is None:
            self.start(tree)
        running = [n for n in tree.nodes if n.status == Status.RUNNING and self._is_leaf(n)]
        if not self.interactive:
            for leaf in running:
                said_at, said = self._said.get(leaf.bt.path, (-1e9, ""))
                text = str(leaf.feedback_message or "")
                if text and text != said and robot_time - said_at >= self.feedback_every_s:
                    name = leaf.bt.path.rsplit("/", 1)[-1]
                    print(f"t={robot_time:7.1f}s  {name}: {text}", file=self.stream)
                    self._said[leaf.bt.path] = (robot_time, text)
            return
        lines = [f"dream-bt  t={robot_time:.1f} s  tick {tick}"]
        for leaf in running:
            branch = leaf.bt.path.split("/")[1:]
            lines.append(" > ".join(branch))
            lines.append(f"    {leaf.feedback_message or '...'}")
        if self.recent:
            lines.append("ended:")
            lines += [f"  {line}" for line in self.recent]
        self.stream.write("\x1b[H\x1b[2J" + "\n".join(lines) + "\n")
        self.stream.flush()

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        """Draw the final state (terminal)."""
        if self.interactive:
            self.update(tree, result.robot_time_s, result.ticks)
