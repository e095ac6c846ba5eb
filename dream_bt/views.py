"""Several views of one running tree at once: the terminal's live view, the live page, the Groot2 publisher.

The runner drives one :class:`~dream_bt.runner.RunView`; :class:`ViewGroup` is one that hands every call to
each of its views in order, so that ``dream-bt run --viz --groot`` needs no change to the runner. A view that
raises is the runner's "live view" fault, as a single view's would be (the run ends as ERROR and the robot
stops), because a view that fails halfway would show a wrong tree.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

from dream_bt.nodes.base import BTNode, Status

if TYPE_CHECKING:
    from dream_bt.builder import BuiltTree
    from dream_bt.result import RunResult
    from dream_bt.runner import RunView


class ViewGroup:
    """A :class:`~dream_bt.runner.RunView` that forwards each call to several views.

    Args:
        views: the views, called in this order (``None`` entries are skipped, for optional views).
    """

    def __init__(self, views: Iterable[RunView | None]) -> None:
        self.views: list[RunView] = [view for view in views if view is not None]

    def start(self, tree: BuiltTree) -> None:
        """Start each view."""
        for view in self.views:
            view.start(tree)

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        """Hand a status change to each view."""
        for view in self.views:
            view.on_status(node, old, new)

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """Hand the end of a tick to each view."""
        for view in self.views:
            view.update(tree, robot_time, tick)

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        """Close every view, even when one raises; the first error is raised after the others closed."""
        first: Exception | None = None
        for view in self.views:
            try:
                view.close(tree, result)
            except Exception as exc:  # the other views still close (a server must release its port)
                first = first or exc
        if first is not None:
            raise first
