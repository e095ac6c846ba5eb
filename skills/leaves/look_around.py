"""LookAround: turn the base in place through full circles with the wrist camera raised, so the memory sees
all around the robot (DREAM Sec. III-B's look-around sweep).

.. code-block:: xml

    <LookAround query="{object}" target="{object_target}" sweep="360"/>

The sweep has two turns. The first, quick one (`floor_speed`) keeps the camera low (`floor_pitch`, the start
pose's 40°) and maps the floor around the base, which the raised camera cannot see; the second, slower one
(`look_speed`, 0.5 rad/s: SLAM's 5 Hz frames lie 6° apart, a tenth of the camera's field of view) tilts it up
to `look_pitch` for the table tops and what lies beyond (`skills.sweep.Sweep`, which Explore and Reacquire
share). The frames reach the memory through perception, beside the tree. With a `query`, the leaf looks for it in
every new frame (`skills.observe.FrameWatch`) and ends at the first that shows it, else localizes it at the end;
it writes `target` when found and succeeds either way (it looked). A previous target in `target` lends its
rejected places: a look-alike where the object was judged gone does not count; and with such a target (the base
drove to where it was, so the floor here is mapped) the look is the table-top turn alone.
"""

from __future__ import annotations

import math
from typing import ClassVar

from py_trees.ports import PortInformation

from dream_bt.nodes.action_node import ERROR_CODE_PORT, error_code_port
from dream_bt.nodes.base import Status
from skills.leaf import SkillLeaf, config_port, watched_target_ports
from skills.observe import FrameWatch
from skills.sweep import Sweep, look_around_phases, table_top_look
from skills.target import Target


class LookAround(SkillLeaf):
    """Sweep the wrist camera around the base, low for the floor and raised for the rest, and integrate what it
    sees."""

    INPUT_PORTS: dict[str, PortInformation] = {
        "query": PortInformation(data_type=str, default_value="", description="localize this after the sweep"),
        "sweep": PortInformation(data_type=float, default_value=360.0, description="degrees each turn covers"),
        "look_pitch": config_port("navigation", "look_pitch", "camera pitch of the main turn (deg below horizon)"),
        "look_speed": config_port("navigation", "look_speed", "turn rate of the main turn (rad/s)"),
        "floor_pitch": config_port("navigation", "floor_pitch", "camera pitch of the floor turn (deg)"),
        "floor_speed": config_port("navigation", "floor_speed", "turn rate of the floor turn (rad/s); 0 skips it"),
        **watched_target_ports("the target if the sweep found it"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {ERROR_CODE_PORT: error_code_port()}
    INOUT_PORTS: ClassVar[frozenset[str]] = frozenset({"target"})

    def on_start(self) -> Status:
        nav = self.navigation
        self.found: Target | None = None
        self.query = str(self.read("query"))
        self.rejected = self.rejected_places(self.query)
        self.watch = (
            FrameWatch(self.memory, self.localizer, self.query, self.rejected, nav.stale_distance)
            if self.query
            else None
        )
        if self.rejected:
            # The target was judged gone from a place the base drove to: the floor here is mapped, and the look
            # is for the tops of things.
            nav = table_top_look(nav)
        self.sweep = Sweep(self.robot, look_around_phases(nav, math.radians(float(self.read("sweep")))))
        self.sweep.start()
        self.feedback(self.sweep.describe())
        return Status.RUNNING

    def on_poll(self) -> Status:
        if self.watch is not None and (seen := self.watch.check()) is not None:
            # A frame of the sweep shows the query: the rest of the turn would only show it again.
            self.robot.base.stop()
            self.found = seen
            self.feedback(f"saw {seen} while looking around")
            return Status.SUCCESS
        if self.sweep.step():
            return self._finish()
        self.feedback(self.sweep.describe())
        return Status.RUNNING

    def _finish(self) -> Status:
        if self.query:
            radius = self.navigation.stale_distance
            outcome = self.localizer.localize(self.query, exclude=self.rejected, exclude_radius=radius)
            if outcome.found:
                self.found = Target.from_localization(outcome, self.now()).rejecting(*self.rejected)
                self.feedback(f"looked around; found {self.found}")
                return Status.SUCCESS
        self.feedback("looked around")
        return Status.SUCCESS

    def on_success(self) -> None:
        if self.found is not None and self.port_given("target"):
            self.write("target", self.found)

    def stop_motion(self) -> None:
        self.robot.base.stop()  # what Sweep.stop does, also when on_start failed before the sweep existed


__all__ = ["LookAround"]
