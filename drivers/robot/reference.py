"""Load UFACTORY's own xArm6 description, the ground truth that dream-bt's robot model is checked against.

The manufacturer's files are licensed third-party data: they are read from a folder outside the repository
(``../shared/robots/xarm6-reference/`` in this project's layout) and never copied into it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

REFERENCE_URDF = "xarm6_robot.urdf"
"""The plain arm (no gripper) inside the reference folder."""

REFERENCE_GRIPPER_URDF = "xarm6_with_gripper.urdf"
"""The arm with the xArm gripper inside the reference folder."""

MOVEIT_LIMITS = "moveit_joint_limits.yaml"
"""UFACTORY's MoveIt joint-limits file inside the reference folder."""

_PACKAGE_RE = re.compile(r"package://(xarm_description|xarm_gripper)/")


class ReferenceModelError(ValueError):
    """The reference folder is missing or does not hold the expected files."""


@dataclass(frozen=True)
class ReferenceArm:
    """The manufacturer's arm as Pinocchio sees it (kinematics only).

    Attributes:
        model: the Pinocchio model of ``xarm6_robot.urdf`` (6 revolute joints, fixed root ``world``).
        folder: the folder it was read from.
        moveit_velocity_limits: per-joint ``max_velocity`` of the MoveIt configuration (rad/s), in joint order.
    """

    model: pin.Model
    folder: Path
    moveit_velocity_limits: np.ndarray

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The names of the movable joints, in configuration order."""
        return tuple(str(n) for n in self.model.names[1:])

    def fk(self, q: np.ndarray, frame: str = "link6") -> np.ndarray:
        """The 4x4 pose of ``frame`` in ``link_base`` (which coincides with the reference's ``world``).

        Args:
            q: the 6 joint angles (rad).
            frame: a frame of the reference model (``link6`` is the flange).

        Raises:
            KeyError: ``frame`` is not in the reference model.
        """
        if not self.model.existFrame(frame):
            raise KeyError(f"the reference model has no frame {frame!r}")
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, np.asarray(q, dtype=float))
        base = data.oMf[self.model.getFrameId("link_base")]
        return np.asarray((base.actInv(data.oMf[self.model.getFrameId(frame)])).homogeneous)


def resolve_package_paths(urdf_text: str, folder: Path) -> str:
    """Rewrite ``package://xarm_description/`` and ``package://xarm_gripper/`` mesh paths to files in ``folder``."""
    return _PACKAGE_RE.sub(lambda m: f"{folder.resolve().as_posix()}/{m.group(1)}/", urdf_text)


def _read_moveit_velocities(path: Path, joint_names: tuple[str, ...]) -> np.ndarray:
    with path.open(encoding="utf-8") as fh:
        doc = yaml.safe_load(fh)
    try:
        limits = doc["joint_limits"]
        return np.array([float(limits[name]["max_velocity"]) for name in joint_names])
    except (KeyError, TypeError) as exc:
        raise ReferenceModelError(
            f"{path}:1: no joint_limits.<joint>.max_velocity for {exc}; expected UFACTORY's MoveIt joint_limits.yaml"
        ) from exc


def load_reference_arm(folder: Path, urdf_name: str = REFERENCE_URDF) -> ReferenceArm:
    """Load the manufacturer's xArm6 from ``folder`` (kinematics only: meshes are not read).

    Args:
        folder: the reference folder, holding ``xarm6_robot.urdf`` and ``moveit_joint_limits.yaml``.
        urdf_name: which URDF in it to load.

    Raises:
        ReferenceModelError: the folder or one of its files is missing or malformed.
    """
    urdf = folder / urdf_name
    if not urdf.is_file():
        raise ReferenceModelError(f"{urdf}:1: the manufacturer's URDF is missing; expected UFACTORY's {urdf_name}")
    text = resolve_package_paths(urdf.read_text(encoding="utf-8"), folder)
    try:
        model = pin.buildModelFromXML(text)
    except (RuntimeError, ValueError) as exc:
        raise ReferenceModelError(f"{urdf}:1: Pinocchio could not read it ({exc}); expected a valid URDF") from exc
    names = tuple(str(n) for n in model.names[1:])
    moveit = folder / MOVEIT_LIMITS
    if not moveit.is_file():
        raise ReferenceModelError(f"{moveit}:1: the MoveIt joint limits are missing; expected {MOVEIT_LIMITS}")
    return ReferenceArm(model=model, folder=folder, moveit_velocity_limits=_read_moveit_velocities(moveit, names))
