"""One rclpy node for the whole backend: its own context, an executor spinning on a background thread, the
subscriptions' activity, and the start-up wait that names the topics that stayed silent.

A ``Ros2Session`` (to come) builds one `RosNode`, hands it to every driver of `drivers.ros2`, waits with
:meth:`RosNode.wait_for_topics`, and calls :meth:`RosNode.close` last. The drivers' callbacks run on the
executor's one thread; the drivers guard what the callbacks share with the tick thread with their own locks.

DDS discovery stays on this machine unless told otherwise: :meth:`RosNode.start` sets
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` when the environment does not say (set it to ``SUBNET`` to reach
drivers on another computer).
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import rclpy
from rclpy.clock import Clock as RclpyClock
from rclpy.clock import ClockType
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, ShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from drivers.interfaces import SensorDropout
from drivers.ros2.config import QosSpec, Topic


def qos_profile(spec: QosSpec) -> QoSProfile:
    """The rclpy profile of a `QosSpec` (keep-last history of its depth)."""
    reliability = ReliabilityPolicy.BEST_EFFORT if spec.reliability == "best_effort" else ReliabilityPolicy.RELIABLE
    durability = DurabilityPolicy.TRANSIENT_LOCAL if spec.durability == "transient_local" else DurabilityPolicy.VOLATILE
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=spec.depth, reliability=reliability, durability=durability)


class SilentTopics(SensorDropout):
    """Subscribed topics that delivered nothing within the wait.

    Attributes:
        topics: the silent topic names, each with what it is for ("/odom (base odometry)").
    """

    def __init__(self, device: str, topics: list[str], timeout_s: float) -> None:
        self.topics = topics
        super().__init__(
            device,
            f"no message on {', '.join(topics)} within {timeout_s:g} s; is the driver that publishes "
            f"{'it' if len(topics) == 1 else 'them'} running, under these names, with ROS_DOMAIN_ID and "
            "ROS_AUTOMATIC_DISCOVERY_RANGE as the robot's?",
        )


@dataclass
class TopicActivity:
    """What one subscription has received: the count and the monotonic time of the last message."""

    name: str
    device: str
    what: str
    count: int = 0
    last_monotonic: float | None = None

    def age(self, now: float) -> float | None:
        """Seconds since the last message, or None before the first."""
        return None if self.last_monotonic is None else now - self.last_monotonic


class RosNode:
    """An rclpy node in its own context, spun by a single-threaded executor on a daemon thread.

    Build it with :meth:`start`. Every subscription made with :meth:`subscribe` is watched: its count and last
    arrival time are kept for :meth:`wait_for_topics` and :meth:`silent`.
    """

    def __init__(self, context: Context, node: Node, executor: SingleThreadedExecutor) -> None:
        self.context = context
        self.node = node
        self._executor = executor
        self._steady = RclpyClock(clock_type=ClockType.STEADY_TIME)
        self._lock = threading.Condition()
        self._activity: dict[str, TopicActivity] = {}
        self._closing: list[Callable[[], None]] = []
        self._closed = False
        self._thread = threading.Thread(target=self._spin, name=f"rclpy:{node.get_name()}", daemon=True)
        self._thread.start()

    @classmethod
    def start(cls, name: str = "dream_bt", namespace: str = "", domain_id: int | None = None) -> RosNode:
        """Initialise a context, create the node and start spinning.

        Args:
            name: the node's name.
            namespace: the node's namespace (topic names in the configuration are absolute, so it names the
                node only).
            domain_id: the ROS domain; None takes ``ROS_DOMAIN_ID`` (0 when unset).

        Raises:
            RuntimeError: rclpy cannot initialise (a broken ROS installation).
        """
        os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # DDS stays on this machine
        context = Context()
        rclpy.init(context=context, domain_id=domain_id)
        node = Node(name, namespace=namespace, context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        return cls(context, node, executor)

    def _spin(self) -> None:
        try:
            while self.context.ok() and not self._closed:
                self._executor.spin_once(timeout_sec=0.05)
        except (ExternalShutdownException, ShutdownException):
            pass  # the context was shut down under the executor: close() is under way

    # ---------------------------------------------------------------------------------------- subscriptions
    def subscribe(self, topic: Topic, msg_type: type, callback: Callable[[Any], None], device: str, what: str) -> Any:
        """Subscribe to a topic and watch its activity.

        Args:
            topic: the name and QoS.
            msg_type: the message class.
            callback: called on the executor thread with each message.
            device: the device it feeds ("base", "camera", ...), for the errors.
            what: what the topic is for ("base odometry"), for the errors.
        """
        activity = TopicActivity(topic.name, device, what)
        with self._lock:
            self._activity[topic.name] = activity

        def watched(msg: Any) -> None:
            with self._lock:
                activity.count += 1
                activity.last_monotonic = time.monotonic()
                self._lock.notify_all()
            callback(msg)

        return self.node.create_subscription(msg_type, topic.name, watched, qos_profile(topic.qos))

    def publisher(self, topic: Topic, msg_type: type) -> Any:
        """A publisher on a topic with its QoS."""
        return self.node.create_publisher(msg_type, topic.name, qos_profile(topic.qos))

    def timer(self, period_s: float, callback: Callable[[], None]) -> Any:
        """A timer on the executor thread, on the steady clock (a paused ``/clock`` does not stop it)."""
        return self.node.create_timer(period_s, callback, clock=self._steady)

    def activity(self) -> dict[str, TopicActivity]:
        """A copy of every watched topic's activity, by name."""
        with self._lock:
            return {
                k: TopicActivity(v.name, v.device, v.what, v.count, v.last_monotonic) for k, v in self._activity.items()
            }

    def _silent_labels(self, names: list[str] | None) -> list[TopicActivity]:
        chosen = self._activity.values() if names is None else [self._activity[n] for n in names]
        return [a for a in chosen if a.count == 0]

    def wait_for_topics(self, timeout_s: float, names: list[str] | None = None) -> None:
        """Wait until every watched topic (or those named) has delivered a message.

        Args:
            timeout_s: how long to wait, in wall seconds.
            names: the topics to wait for (None: every subscription made so far).

        Raises:
            SilentTopics: naming each topic that stayed silent (the device of the first one is its device).
            KeyError: a name that is not subscribed.
        """
        deadline = time.monotonic() + timeout_s
        with self._lock:
            while silent := self._silent_labels(names):
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    labels = [f"{a.name} ({a.what})" for a in silent]
                    raise SilentTopics(silent[0].device, labels, timeout_s)
                self._lock.wait(remaining)

    def silent(self, max_age_s: float) -> list[str]:
        """The watched topics with no message in the last `max_age_s` seconds (or none at all)."""
        now = time.monotonic()
        with self._lock:
            return [a.name for a in self._activity.values() if a.count == 0 or (a.age(now) or 0.0) > max_age_s]

    # ------------------------------------------------------------------------------------------- lifecycle
    def on_close(self, fn: Callable[[], None]) -> None:
        """Call `fn` in :meth:`close`, before the node goes (the drivers' last zero-velocity command)."""
        self._closing.append(fn)

    def close(self) -> None:
        """Run the close hooks (each once, failures ignored), stop spinning, destroy the node, shut down."""
        if self._closed:
            return
        for fn in self._closing:
            try:
                fn()
            except Exception as exc:  # one hook failing must not keep the node alive
                self.node.get_logger().error(f"close hook failed: {type(exc).__name__}: {exc}")
        self._closed = True
        self._thread.join(timeout=2.0)
        self._executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        if self.context.ok():
            rclpy.shutdown(context=self.context)

    def __enter__(self) -> RosNode:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class RosClock:
    """Robot time: the node's ROS clock (``use_sim_time`` makes it follow ``/clock``), in seconds."""

    def __init__(self, node: RosNode) -> None:
        self._clock = node.node.get_clock()

    def now(self) -> float:
        """Robot time in seconds."""
        return float(self._clock.now().nanoseconds) * 1e-9
