"""The backend's node: the start-up wait returns once every topic spoke, and names the ones that stayed silent."""

from __future__ import annotations

import time
from collections.abc import Iterator

import pytest
from nav_msgs.msg import Odometry
from ros2_helpers import Graph, ros_graph

from drivers.interfaces import SensorDropout
from drivers.ros2.node import RosClock, SilentTopics


@pytest.fixture(scope="module")
def graph() -> Iterator[Graph]:
    with ros_graph() as g:
        yield g


def test_a_silent_topic_is_named_after_the_timeout(graph: Graph) -> None:
    cfg = graph.config()
    graph.node.subscribe(cfg.base.odom, Odometry, lambda _m: None, "base", "base odometry")
    graph.node.subscribe(cfg.slam.pose, Odometry, lambda _m: None, "slam", "SLAM odometry")
    pub = graph.publisher(cfg.base.odom, Odometry)
    pub.publish(Odometry())
    start = time.monotonic()
    with pytest.raises(SilentTopics) as info:
        graph.node.wait_for_topics(0.5, [cfg.base.odom.name, cfg.slam.pose.name])
    assert 0.5 <= time.monotonic() - start < 5.0
    assert isinstance(info.value, SensorDropout)
    assert info.value.topics == [f"{cfg.slam.pose.name} (SLAM odometry)"]
    assert cfg.slam.pose.name in str(info.value) and cfg.base.odom.name not in str(info.value)
    assert info.value.device == "slam"


def test_the_wait_returns_when_every_topic_spoke(graph: Graph) -> None:
    cfg = graph.config()
    got: list[Odometry] = []
    graph.node.subscribe(cfg.base.odom, Odometry, got.append, "base", "base odometry")
    pub = graph.publisher(cfg.base.odom, Odometry)
    pub.publish(Odometry())
    graph.node.wait_for_topics(10.0, [cfg.base.odom.name])
    assert len(got) == 1
    assert graph.node.activity()[cfg.base.odom.name].count == 1
    assert cfg.base.odom.name not in graph.node.silent(60.0)


def test_the_clock_is_the_ros_clock(graph: Graph) -> None:
    clock = RosClock(graph.node)
    assert abs(clock.now() - time.time()) < 1.0  # system time without use_sim_time
