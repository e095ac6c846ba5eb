"""A small ROS 2 graph for the tests of `drivers.ros2`: the backend's node and a peer node standing in for the
robot's drivers, on a domain of their own, with topics under a prefix of their own.

``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` is set by tests/conftest.py before any context is initialised, so
DDS never leaves this machine; a random domain id and a random topic prefix per test keep concurrent test runs
on this machine apart.
"""

from __future__ import annotations

import os
import random
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from drivers.ros2.config import QosSpec, Ros2Config, Topic
from drivers.ros2.node import RosNode, qos_profile

assert os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE") == "LOCALHOST", "tests/conftest.py must set it first"

WAIT_S = 10.0
"""The longest any wait in these tests may take (a busy 2-core machine discovers slowly)."""


def wait_until(predicate: Callable[[], bool], timeout_s: float = WAIT_S, what: str = "the condition") -> None:
    """Wait until `predicate()` holds, checking every 5 ms.

    Raises:
        AssertionError: it did not within `timeout_s`.
    """
    done = threading.Event()
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        done.wait(0.005)


@dataclass
class Recorder:
    """The messages a peer subscription received, in order."""

    messages: list[Any] = field(default_factory=list)

    def __call__(self, msg: Any) -> None:
        self.messages.append(msg)


@dataclass
class Graph:
    """The backend's node, the peer node, and a configuration whose topics are under a fresh prefix."""

    node: RosNode
    peer: RosNode
    domain_id: int

    def config(self) -> Ros2Config:
        """The default configuration under a prefix no other test uses."""
        return Ros2Config().with_prefix(f"/t{uuid.uuid4().hex[:10]}")

    def publisher(self, topic: Topic, msg_type: type, subscribers: int = 1, on: RosNode | None = None) -> Any:
        """A reliable peer publisher, returned once the backend's subscription (on `on`, the graph's backend
        node by default) has matched it."""
        backend = on or self.node
        pub = self.peer.node.create_publisher(msg_type, topic.name, 10)
        # Both sides must have discovered each other: a best-effort reader drops what comes from a writer it has
        # not matched yet, even when the writer already matched it.
        wait_until(
            lambda: pub.get_subscription_count() >= subscribers and backend.node.count_publishers(topic.name) >= 1,
            what=f"a subscriber on {topic.name}",
        )
        return pub

    def subscription(self, topic: Topic, msg_type: type, publishers: int = 1, on: RosNode | None = None) -> Recorder:
        """A peer subscription recording what arrives, returned once it matched the backend's publisher (on
        `on`, the graph's backend node by default)."""
        backend = on or self.node
        recorder = Recorder()
        qos = qos_profile(QosSpec("reliable", "volatile", 100))
        sub = self.peer.node.create_subscription(msg_type, topic.name, recorder, qos)
        wait_until(
            lambda: sub.get_publisher_count() >= publishers and backend.node.count_subscribers(topic.name) >= 1,
            what=f"a publisher on {topic.name}",
        )
        return recorder


@contextmanager
def ros_graph() -> Iterator[Graph]:
    """The backend's node and a peer node on a random domain (closed after)."""
    domain = random.SystemRandom().randint(1, 100)
    node = RosNode.start("dream_bt_test", domain_id=domain)
    peer = RosNode.start("robot_peer", domain_id=domain)
    try:
        yield Graph(node, peer, domain)
    finally:
        peer.close()
        node.close()
