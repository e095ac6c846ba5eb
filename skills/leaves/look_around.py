"""LookAround: turn the base in place through full circles with the wrist camera raised, so the memory sees
all around the robot (DREAM Sec. III-B's look-around sweep).

.. code-block:: xml

    <LookAround query="{object}" target="{object_target}" sweep="360"/>

The sweep has two turns. The first, quick one (`floor_speed`) keeps the camera low (`floor_pitch`, the start
pose's 40°) and maps the floor around the base, which the raised camera cannot see; the second, slower one
(`look_speed`, 0.5 rad/s: SLAM's 5 Hz frames lie 6° apart, a tenth of the camera's field of view) tilts it up
to `look_pitch` for the table tops and what lies beyond. The frames reach the memory through perception,
beside the tree. With a `query`, the leaf localizes it at the end and writes `target` when found; it succeeds
either way (it looked).
"""

from __future__ import annotations

import math

from py_trees.ports import PortInformation

from dream_bt.nodes.action_node import ERROR_CODE_PORT, error_code_port
from dream_bt.nodes.base import Status
from drivers.interfaces import wrap_angle
from skills.camera_view import look_configuration, move_arm
from skills.leaf import SkillLeaf, config_port, target_port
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
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {
        "target": target_port("the target if the sweep found it", required=False),
        ERROR_CODE_PORT: error_code_port(),
    }

    def on_start(self) -> Status:
        nav = self.navigation
        self.sweep = math.radians(float(self.read("sweep")))
        self.turns = [(nav.look_pitch, nav.look_speed)]
        if nav.floor_speed > 0:
            self.turns.insert(0, (nav.floor_pitch, nav.floor_speed))
        self.found: Target | None = None
        self._next_turn()
        return Status.RUNNING

    def _next_turn(self) -> None:
        pitch, self.speed = self.turns.pop(0)
        self.turned = 0.0
        self.last_heading = self.robot.slam.base_pose().theta
        self.arm_ready_at = self.now() + move_arm(self.robot.arm, look_configuration(pitch))
        self.pitch = pitch
        self.feedback(f"tilting the camera to {pitch:.0f}°")

    def on_poll(self) -> Status:
        if self.now() < self.arm_ready_at:
            return Status.RUNNING
        heading = self.robot.slam.base_pose().theta
        self.turned += abs(wrap_angle(heading - self.last_heading))
        self.last_heading = heading
        if self.turned >= self.sweep:
            self.robot.base.stop()
            if self.turns:
                self._next_turn()
                return Status.RUNNING
            return self._finish()
        self.robot.base.set_velocity(0.0, 0.0, min(self.speed, self.robot.base.limits.max_wz))
        self.feedback(
            f"looking around at {self.pitch:.0f}°: {math.degrees(self.turned):.0f}/{math.degrees(self.sweep):.0f}°"
        )
        return Status.RUNNING

    def _finish(self) -> Status:
        query = str(self.read("query"))
        if query:
            outcome = self.localizer.localize(query)
            if outcome.found:
                self.found = Target.from_localization(outcome, self.now())
                self.feedback(f"looked around; found {self.found}")
                return Status.SUCCESS
        self.feedback("looked around")
        return Status.SUCCESS

    def on_success(self) -> None:
        if self.found is not None and self.port_given("target"):
            self.write("target", self.found)

    def stop_motion(self) -> None:
        self.robot.base.stop()


__all__ = ["LookAround"]
