"""Save and load a whole memory (voxels, observations, configuration) as one `.npz` file, atomically.

The file is written to a temporary name in the same folder, flushed and fsynced, then renamed over the target
(`os.replace`), so a crash leaves either the old snapshot or the new one, never a half-written file.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from memory.config import MemoryConfig
from memory.observations import Observation

if TYPE_CHECKING:
    from memory.spatial_memory import SpatialMemory

FORMAT = "dream-bt-memory"
VERSION = 1


class SnapshotError(ValueError):
    """A snapshot file is missing, truncated or not a memory snapshot."""


def save_snapshot(memory: SpatialMemory, path: Path) -> None:
    """Write `memory` to `path` atomically.

    Raises:
        OSError: if the folder is not writable.
    """
    path = Path(path)
    arrays: dict[str, np.ndarray] = {f"vox_{k}": v for k, v in memory.voxels.state().items()}
    blobs: list[bytes] = []
    offset = 0
    records: list[dict[str, Any]] = []
    obs_list = list(memory.observations)
    for obs in obs_list:
        rec: dict[str, Any] = {
            "id": obs.obs_id,
            "t": obs.timestamp,
            "kf": obs.is_keyframe,
            "shape": list(obs.image_shape),
            "stride": obs.depth_stride,
        }
        for name, blob in (("color", obs.color_jpeg), ("depth", obs.depth_png)):
            if blob is not None:
                rec[name] = [offset, len(blob)]
                blobs.append(blob)
                offset += len(blob)
        if obs.features is not None:
            arrays[f"feat_{obs.obs_id}"] = obs.features
        records.append(rec)
    arrays["obs_pose"] = np.stack([o.pose for o in obs_list]) if obs_list else np.zeros((0, 4, 4))
    arrays["obs_opt"] = np.stack([o.optimised_pose for o in obs_list]) if obs_list else np.zeros((0, 4, 4))
    arrays["obs_k"] = np.stack([o.intrinsics for o in obs_list]) if obs_list else np.zeros((0, 3, 3))
    arrays["blobs"] = np.frombuffer(b"".join(blobs), dtype=np.uint8)
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "config": memory.config.to_dict(),
        "next_id": memory._next_id,
        "last_time": memory.last_time,
        "observations": records,
    }
    arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)  # type: ignore[arg-type]
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    try:  # make the rename itself durable
        dfd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:  # pragma: no cover - some file systems refuse directory fsync
        pass


def load_snapshot(path: Path) -> SpatialMemory:
    """Read a snapshot written by `save_snapshot`.

    Raises:
        SnapshotError: if the file is missing, truncated or not a memory snapshot.
    """
    from memory.spatial_memory import SpatialMemory

    path = Path(path)
    expected = "a memory snapshot written by SpatialMemory.save"
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(bytes(data["meta"]).decode())
            if meta.get("format") != FORMAT or meta.get("version") != VERSION:
                raise SnapshotError(
                    f"{path}: format {meta.get('format')!r} v{meta.get('version')}; expected {expected}"
                )
            memory = SpatialMemory(MemoryConfig.from_dict(meta["config"]))
            memory.voxels.load_state({k[4:]: data[k] for k in data.files if k.startswith("vox_")})
            blobs = bytes(data["blobs"])
            poses, opt, ks = data["obs_pose"], data["obs_opt"], data["obs_k"]
            observations = []
            for i, rec in enumerate(meta["observations"]):

                def blob(name: str, rec: dict[str, Any] = rec) -> bytes | None:
                    if name not in rec:
                        return None
                    start, size = rec[name]
                    return blobs[start : start + size]

                key = f"feat_{rec['id']}"
                observations.append(
                    Observation(
                        obs_id=int(rec["id"]),
                        timestamp=float(rec["t"]),
                        pose=np.array(poses[i]),
                        optimised_pose=np.array(opt[i]),
                        intrinsics=np.array(ks[i]),
                        is_keyframe=bool(rec["kf"]),
                        image_shape=(int(rec["shape"][0]), int(rec["shape"][1])),
                        depth_stride=int(rec["stride"]),
                        color_jpeg=blob("color"),
                        depth_png=blob("depth"),
                        features=np.array(data[key]) if key in data.files else None,
                    )
                )
            memory.observations.replace_all(observations)
            memory._next_id = int(meta["next_id"])
            memory.last_time = float(meta["last_time"])
    except SnapshotError:
        raise
    except FileNotFoundError as exc:
        raise SnapshotError(f"{path}: no such file; expected {expected}") from exc
    except (OSError, ValueError, KeyError, IndexError, TypeError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        raise SnapshotError(f"{path}: cannot be read as a snapshot ({exc}); expected {expected}") from exc
    return memory
