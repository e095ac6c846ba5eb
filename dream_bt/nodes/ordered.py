"""The two shapes of BehaviorTree.CPP's sequences and fallbacks, written once.

A Sequence and a Fallback are the same loop with the roles of SUCCESS and FAILURE swapped: the *decisive*
result of a child ends the node with that result, the other result moves on to the next child, and when every
child has moved on the node ends with the other result. Each comes in two shapes:

* :class:`OrderedComposite` remembers the running child and resumes there (``Sequence``, ``Fallback``, and
  with its two settings ``SequenceWithMemory``);
* :class:`ReactiveComposite` re-ticks every child from the first on each tick and halts the others when one
  runs (``ReactiveSequence``, ``ReactiveFallback``).
"""

from __future__ import annotations

from typing import ClassVar

from py_trees.behaviour import Behaviour

from dream_bt.nodes.base import SKIPPED, BTControl, Status, TickSteps, halt_child


class OrderedComposite(BTControl):
    """Children in order from the remembered one; the decisive result completes the node and resets it.

    Two class settings give ``SequenceWithMemory`` from the same loop: :attr:`ONE_CHILD_PER_TICK` (a child that
    was IDLE and completed hands control back to the tree, BT.CPP's ``requiresWakeUp() && prev_status == IDLE``
    return) and :attr:`KEEP_POSITION` (a decisive child halts only itself and the children after it, and
    neither it nor a halt moves the index back to the first child).
    """

    DECISIVE: ClassVar[Status] = Status.FAILURE
    EXHAUSTED: ClassVar[Status] = Status.SUCCESS
    ONE_CHILD_PER_TICK: ClassVar[bool] = False
    KEEP_POSITION: ClassVar[bool] = False

    def __init__(self, name: str, children: list[Behaviour] | None = None) -> None:
        super().__init__(name=name, children=children)
        self.index = 0
        self.skipped_count = 0

    def tick_node(self) -> TickSteps:
        """Run children from the remembered one until one is decisive or all have passed."""
        children = self.bt_children
        if self.status not in (Status.RUNNING, Status.SUCCESS, Status.FAILURE):
            self.skipped_count = 0
        self.status = Status.RUNNING
        while self.index < len(children):
            child = children[self.index]
            self.current_child = child
            previous = child.status
            result = yield from child.tick()
            if result == Status.RUNNING:
                return Status.RUNNING
            if result == self.DECISIVE:
                self._stop_at_decisive_child()
                return self.DECISIVE
            self.index += 1
            if result == SKIPPED:
                self.skipped_count += 1
            elif self.ONE_CHILD_PER_TICK and previous == Status.INVALID and self.index < len(children):
                return Status.RUNNING
        all_skipped = self.skipped_count == len(children)
        self.reset_children()
        self.index = 0
        # BT.CPP clears the count here too: a node left RUNNING by an all-skipped tick is still active next
        # tick, so the count would not be cleared at the start and the next all-skipped tick would not be one.
        self.skipped_count = 0
        return SKIPPED if all_skipped else self.EXHAUSTED

    def _stop_at_decisive_child(self) -> None:
        if self.KEEP_POSITION:
            for later in self.bt_children[self.index :]:
                halt_child(later)
        else:
            self.reset_children()
            self.index = 0

    def on_halt(self) -> None:
        """Start from the first child next time (unless the node keeps its position)."""
        if not self.KEEP_POSITION:
            self.index = 0


class ReactiveComposite(BTControl):
    """Every child from the first on each tick; a running child halts the others."""

    DECISIVE: ClassVar[Status] = Status.FAILURE
    EXHAUSTED: ClassVar[Status] = Status.SUCCESS

    def tick_node(self) -> TickSteps:
        """Tick from the first child; RUNNING halts the others, the decisive result resets all."""
        children = self.bt_children
        all_skipped = True
        self.status = Status.RUNNING
        for index, child in enumerate(children):
            self.current_child = child
            result = yield from child.tick()
            all_skipped = all_skipped and result == SKIPPED
            if result == Status.RUNNING:
                for other_index, other in enumerate(children):
                    if other_index != index:
                        halt_child(other)
                return Status.RUNNING
            if result == self.DECISIVE:
                self.reset_children()
                return self.DECISIVE
            if result == SKIPPED:
                halt_child(child)
        self.reset_children()
        return SKIPPED if all_skipped else self.EXHAUSTED
