"""The snapshot file format: a whole memory's parts (voxels, removal records, observations, configuration) as one
`.npz` file, written atomically.

This module only knows the parts (`SnapshotParts`); `SpatialMemory.save` and `SpatialMemory.load` take a memory
apart and put it back together, so the format does not depend on the memory class (no import cycle).

The file is written to a temporary name in the same folder, flushed and fsynced, then renamed over the target
(`os.replace`), so a crash leaves either the old snapshot or the new one, never a half-written file. Version 2
adds the feature weights, the removal records and each observation's reference keyframe and relative pose;
version 1 files still load (features weighted by counts, no removal records, no relative poses). The retained
geometry of global resets (`memory.retained`, arrays ``rt_*``) is optional: a file without it loads with none.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from memory.config import MemoryConfig
from memory.observations import Observation

FORMAT = "dream-bt-memory"
VERSION = 2
READABLE = (1, 2)


class SnapshotError(ValueError):
    """A snapshot file is missing, truncated or not a memory snapshot."""


@dataclass
class SnapshotParts:
    """Everything a snapshot holds.

    Attributes:
        config: the memory's configuration.
        voxels: `VoxelMap.state()` arrays.
        removals: `RemovalLog.state()` arrays (None: a version 1 file, which had none).
        observations: the stored observations, oldest first.
        next_id: the id the next frame gets by default.
        last_time: the latest observation time.
        last_keyframe: the id of the latest keyframe (the reference of the next intermediate frame).
        newest_pruned_time: the latest time of any pruned observation (-inf: none).
        retained: `RetainedGeometry.state()` arrays (None: a file written before the record existed).
    """

    config: MemoryConfig
    voxels: dict[str, np.ndarray]
    removals: dict[str, np.ndarray] | None
    observations: list[Observation]
    next_id: int
    last_time: float
    last_keyframe: int | None
    newest_pruned_time: float = -np.inf
    retained: dict[str, np.ndarray] | None = None


def _observation_records(observations: list[Observation], arrays: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    """JSON records of the observations; their blobs, features and poses go into `arrays`."""
    blobs: list[bytes] = []
    offset = 0
    records: list[dict[str, Any]] = []
    for obs in observations:
        rec: dict[str, Any] = {
            "id": obs.obs_id,
            "t": obs.timestamp,
            "kf": obs.is_keyframe,
            "shape": list(obs.image_shape),
            "stride": obs.depth_stride,
            "ref": obs.reference,
        }
        for name, blob in (("color", obs.color_jpeg), ("depth", obs.depth_png)):
            if blob is not None:
                rec[name] = [offset, len(blob)]
                blobs.append(blob)
                offset += len(blob)
        if obs.features is not None:
            arrays[f"feat_{obs.obs_id}"] = obs.features
        records.append(rec)
    n = len(observations)
    arrays["obs_pose"] = np.stack([o.pose for o in observations]) if n else np.zeros((0, 4, 4))
    arrays["obs_opt"] = np.stack([o.optimised_pose for o in observations]) if n else np.zeros((0, 4, 4))
    arrays["obs_k"] = np.stack([o.intrinsics for o in observations]) if n else np.zeros((0, 3, 3))
    rel = [o.relative if o.relative is not None else np.full((4, 4), np.nan) for o in observations]
    arrays["obs_rel"] = np.stack(rel) if n else np.zeros((0, 4, 4))
    arrays["blobs"] = np.frombuffer(b"".join(blobs), dtype=np.uint8)
    return records


def save_snapshot(path: Path, parts: SnapshotParts) -> None:
    """Write the parts to `path` atomically.

    Raises:
        OSError: if the folder is not writable.
    """
    path = Path(path)
    arrays: dict[str, np.ndarray] = {f"vox_{k}": v for k, v in parts.voxels.items()}
    arrays.update({f"rm_{k}": v for k, v in (parts.removals or {}).items()})
    arrays.update({f"rt_{k}": v for k, v in (parts.retained or {}).items()})
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "config": parts.config.to_dict(),
        "next_id": parts.next_id,
        "last_time": parts.last_time,
        "last_keyframe": parts.last_keyframe,
        "newest_pruned_time": parts.newest_pruned_time if np.isfinite(parts.newest_pruned_time) else None,
        "observations": _observation_records(parts.observations, arrays),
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


def _read_observations(data: Any, meta: dict[str, Any]) -> list[Observation]:
    blobs = bytes(data["blobs"])
    poses, opt, ks = data["obs_pose"], data["obs_opt"], data["obs_k"]
    rels = data["obs_rel"] if "obs_rel" in data.files else None
    observations = []
    for i, rec in enumerate(meta["observations"]):

        def blob(name: str, rec: dict[str, Any] = rec) -> bytes | None:
            if name not in rec:
                return None
            start, size = rec[name]
            return blobs[start : start + size]

        key = f"feat_{rec['id']}"
        rel = np.array(rels[i]) if rels is not None and np.all(np.isfinite(rels[i])) else None
        ref = rec.get("ref")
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
                reference=int(ref) if ref is not None and rel is not None else None,
                relative=rel if ref is not None else None,
            )
        )
    return observations


def load_snapshot(path: Path) -> SnapshotParts:
    """Read the parts of a snapshot written by `save_snapshot` (version 1 or 2).

    Raises:
        SnapshotError: if the file is missing, truncated or not a memory snapshot.
    """
    path = Path(path)
    expected = "a memory snapshot written by SpatialMemory.save"
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(bytes(data["meta"]).decode())
            if meta.get("format") != FORMAT or meta.get("version") not in READABLE:
                raise SnapshotError(
                    f"{path}: format {meta.get('format')!r} v{meta.get('version')}; expected {expected}"
                )
            removals = {k[3:]: np.array(data[k]) for k in data.files if k.startswith("rm_")}
            retained = {k[3:]: np.array(data[k]) for k in data.files if k.startswith("rt_")}
            last_kf = meta.get("last_keyframe")
            pruned_t = meta.get("newest_pruned_time")
            return SnapshotParts(
                config=MemoryConfig.from_dict(meta["config"]),
                voxels={k[4:]: np.array(data[k]) for k in data.files if k.startswith("vox_")},
                removals=removals or None,
                observations=_read_observations(data, meta),
                next_id=int(meta["next_id"]),
                last_time=float(meta["last_time"]),
                last_keyframe=int(last_kf) if last_kf is not None else None,
                newest_pruned_time=float(pruned_t) if pruned_t is not None else -np.inf,
                retained=retained or None,
            )
    except SnapshotError:
        raise
    except FileNotFoundError as exc:
        raise SnapshotError(f"{path}: no such file; expected {expected}") from exc
    except (OSError, ValueError, KeyError, IndexError, TypeError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        raise SnapshotError(f"{path}: cannot be read as a snapshot ({exc}); expected {expected}") from exc
