"""RMP never resurrects removed objects, and never removes objects that appeared later (issue 9, section 1).

A keyframe A sees a box; a later frame B (keyframe, or intermediate frame with or without kept depth) sees the
place empty and Eq. (1)-(2) remove the box; then a pose-graph update moves A by more than tau_trans, through each
of the three branches. The box must not come back, not even a correction's distance away. The reverse: A sees the
place empty, a later frame C sees a box that appeared; moving A must leave the box.
"""

from __future__ import annotations

import numpy as np
import pytest

from memory.config import MemoryConfig
from memory.features import RandomColourProjection
from memory.rmp import RmpBranch
from memory.spatial_memory import SpatialMemory
from memory.synthetic import Box, RoomRenderer, default_room, look_at, tour_intrinsics

SHAPE = (120, 160)
K = tour_intrinsics(SHAPE)
# the red box off the 5 cm grid (real surfaces do not lie on voxel boundaries), and the room without it
RED_BOX = Box((-2.213, 1.412, 0.0), (0.4, 0.4, 0.387), (200, 30, 30))
ROOM = [b for b in default_room() if b.colour != (200, 30, 30)]
# the box region, grown by 0.2 m sideways so that a copy moved by the correction counts too (not the floor)
BOX_LO, BOX_HI = np.array([-2.413, 1.212, 0.07]), np.array([-1.613, 2.012, 0.45])
A_POSE = look_at(np.array([-0.9, 0.6, 1.2]), np.array([-2.0, 1.6, 0.2]))
B_POSE = look_at(np.array([-0.7, 1.0, 1.2]), np.array([-2.0, 1.6, 0.2]))
ELSEWHERE = [look_at(np.array([0.0, 0.0, 1.2]), np.array(t)) for t in ((2.0, -1.6, 0.5), (2.5, 1.0, 0.5))]
# which keyframes the update moves: [elsewhere 0, elsewhere 1, A]; A is always among them
BRANCHES = {RmpBranch.GLOBAL: [0, 1, 2], RmpBranch.REGIONAL: [1, 2], RmpBranch.LOCAL: [2]}
WITNESSES = ["keyframe", "intermediate", "intermediate-without-depth"]


@pytest.fixture(scope="module")
def renderers() -> tuple[RoomRenderer, RoomRenderer]:
    """(room with the box, room without it)."""
    return RoomRenderer([*ROOM, RED_BOX]), RoomRenderer(ROOM)


def correction(pose: np.ndarray) -> np.ndarray:
    """The pose-graph's correction: 0.15 m along x and 0.05 m along y (above tau_trans = 0.1 m)."""
    shift = np.eye(4)
    shift[:2, 3] = (0.15, 0.05)
    return shift @ pose


def box_voxels(memory: SpatialMemory) -> int:
    return int(memory.points_in_box(BOX_LO, BOX_HI)[0].size)


class Scene:
    def __init__(self, witness: str) -> None:
        # w_rt = 2 observations keep features; "without depth" makes older intermediate frames drop theirs
        cfg = MemoryConfig.preset(
            "dream", feature_dim=16, depth_stride=1, w_rt=2, retain_old_depth=witness != "intermediate-without-depth"
        )
        self.memory = SpatialMemory(cfg)
        self.encoder = RandomColourProjection(dim=16, patch=8, seed=1)
        self.t = 0.0

    def add(self, renderer: RoomRenderer, pose: np.ndarray, keyframe: bool) -> int:
        rgb, depth = renderer.render(K, pose, SHAPE)
        self.t += 1.0
        features = self.encoder.encode_image(rgb)
        return self.memory.add_frame(rgb, depth, K, pose, self.t, features, keyframe).obs_id

    def update(self, branch: RmpBranch) -> None:
        poses = {i: correction(self.memory.get_image(i).pose) for i in BRANCHES[branch]}
        report = self.memory.apply_pose_graph_update(poses)
        assert report.branch == branch


def build(witness: str, first: RoomRenderer, later: RoomRenderer) -> tuple[Scene, int, int]:
    """Two keyframes looking elsewhere, A (keyframe) in `first`, the witness in `later`, then three more frames
    elsewhere (so that an intermediate witness leaves the last w_rt). Returns the scene and the box voxels after A
    and after the witness."""
    scene = Scene(witness)
    for pose in ELSEWHERE:
        scene.add(first, pose, keyframe=True)
    scene.add(first, A_POSE, keyframe=True)
    after_a = box_voxels(scene.memory)
    witness_id = scene.add(later, B_POSE, keyframe=witness == "keyframe")
    after_witness = box_voxels(scene.memory)
    for _ in range(3):
        scene.add(later, ELSEWHERE[0], keyframe=False)
    obs = scene.memory.observations.get(witness_id)
    assert obs is not None and (obs.depth_png is None) == (witness == "intermediate-without-depth")
    return scene, after_a, after_witness


@pytest.mark.parametrize("witness", WITNESSES)
@pytest.mark.parametrize("branch", list(BRANCHES))
def test_a_removed_box_stays_removed(renderers, branch: RmpBranch, witness: str) -> None:
    with_box, without = renderers
    scene, seen, after_removal = build(witness, with_box, without)
    assert seen > 100 and after_removal == 0  # A saw the box, the witness removed all of it
    scene.update(branch)
    assert box_voxels(scene.memory) == 0


@pytest.mark.parametrize(
    ("branch", "witness"),
    # global reintegration resets the map and rebuilds what it can: a frame that dropped its depth is not among it
    [(b, w) for b in BRANCHES for w in WITNESSES if (b, w) != (RmpBranch.GLOBAL, "intermediate-without-depth")],
)
def test_a_box_that_appeared_later_stays(renderers, branch: RmpBranch, witness: str) -> None:
    with_box, without = renderers
    scene, empty, appeared = build(witness, without, with_box)
    assert empty == 0 and appeared > 100
    scene.update(branch)
    # an intermediate witness is attached to A and moves with it, still in the grown box region
    assert box_voxels(scene.memory) >= 0.9 * appeared
