"""Snapshots: a round trip restores the memory; writing is atomic; bad files give a clear error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from memory import snapshot
from memory.snapshot import SnapshotError
from memory.spatial_memory import SpatialMemory
from tests.memory.conftest import BLUE, RED, add, camera_at, image, small_config, wall_depth


def built(encoder) -> SpatialMemory:
    mem = SpatialMemory(small_config(w_rt=2))
    for i in range(6):
        add(mem, encoder, image(RED if i % 2 else BLUE), wall_depth(2.0 - 0.1 * i), camera_at(0.1 * i), i, i % 3 == 0)
    add(mem, encoder, image(RED), wall_depth(2.5), camera_at(0.5), 6)  # sees through the nearer walls: removals
    mem.apply_pose_graph_update({0: camera_at(0.01)})
    return mem


def test_round_trip(tmp_path: Path, encoder) -> None:
    mem = built(encoder)
    path = tmp_path / "memory.npz"
    mem.save(path)
    back = SpatialMemory.load(path)
    assert back.config == mem.config
    assert len(back) == len(mem)
    order_a, order_b = np.argsort(mem.voxels.keys(mem.voxels.slots)), np.argsort(back.voxels.keys(back.voxels.slots))
    for name in ("positions", "counts", "feature_weights", "times", "image_ids", "keyframe_image_ids", "features"):
        a = getattr(mem.voxels, name)()[order_a]
        b = getattr(back.voxels, name)()[order_b]
        assert np.array_equal(a, b), name
    assert [o.obs_id for o in back.observations] == [o.obs_id for o in mem.observations]
    for a, b in zip(mem.observations, back.observations, strict=True):
        assert (a.is_keyframe, a.timestamp, a.color_jpeg, a.depth_png) == (
            b.is_keyframe,
            b.timestamp,
            b.color_jpeg,
            b.depth_png,
        )
        assert np.array_equal(a.pose, b.pose) and np.array_equal(a.optimised_pose, b.optimised_pose)
        assert a.reference == b.reference
        assert (a.relative is None and b.relative is None) or np.array_equal(a.relative, b.relative)
        assert (a.features is None) == (b.features is None)
        if a.features is not None:
            assert np.array_equal(a.features, b.features)
    assert back.observations.nbytes() == mem.observations.nbytes()
    ta, tb = mem.removals.table(), back.removals.table()
    assert ta.keys.size > 0 and np.array_equal(ta.keys, tb.keys) and np.array_equal(ta.times, tb.times)
    q = encoder.colour_feature(RED)
    assert np.allclose(back.best_voxels(q, 3).scores, mem.best_voxels(q, 3).scores)
    # the loaded memory goes on working
    add(back, encoder, image(RED), wall_depth(1.0), camera_at(), 10.0)


def test_a_crash_while_writing_leaves_the_old_file(tmp_path: Path, encoder, monkeypatch) -> None:
    mem = built(encoder)
    path = tmp_path / "memory.npz"
    mem.save(path)
    before = path.read_bytes()

    def crash(fh, **arrays):
        fh.write(b"PK\x03\x04 half a file")
        raise OSError("disk full")

    monkeypatch.setattr(snapshot.np, "savez", crash)
    with pytest.raises(OSError, match="disk full"):
        mem.save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["memory.npz"]


def test_bad_files(tmp_path: Path) -> None:
    with pytest.raises(SnapshotError, match="no such file"):
        SpatialMemory.load(tmp_path / "missing.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(SnapshotError, match=r"junk\.npz: cannot be read as a snapshot"):
        SpatialMemory.load(junk)
    other = tmp_path / "other.npz"
    np.savez(other, meta=np.frombuffer(b'{"format": "x", "version": 1}', np.uint8))
    with pytest.raises(SnapshotError, match="format 'x'"):
        SpatialMemory.load(other)
    assert issubclass(SnapshotError, ValueError)
