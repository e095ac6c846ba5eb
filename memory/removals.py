"""Where and when Eq. (1)-(2) removed voxels, so that re-integrating an older observation never resurrects them.

A refresh (RMP) takes an old observation out at its old pose and puts it back at its optimised pose. Its points
went into the map long before a later observation saw some of those places empty and removed the voxels there;
putting the old points back would bring a moved object back where it was. So every removal is recorded as
(voxel key, time, removing observation), and a re-integrated observation of time t contributes nothing to a voxel
cell that a removal after t cleared (and takes nothing out of it, since its points there are already gone).

Records of observations still stored are kept per observation, because a refresh re-runs the removal of the
observations it moves (their old records were made at the old pose and are replaced). Records of observations that
were pruned can never be re-run: they are folded into one table of the latest removal time per voxel cell, which
is bounded by the extent of the map, not by time. A record older than every stored observation can filter nothing
and is forgotten.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class RemovalTable:
    """The latest removal time of each voxel cell that was ever cleared (sorted keys).

    Attributes:
        keys: sorted unique int64 voxel keys.
        times: the latest removal time of each key.
    """

    keys: np.ndarray
    times: np.ndarray

    def removed_after(self, keys: np.ndarray, t: float) -> np.ndarray:
        """Bool mask over `keys`: the cell was cleared by a removal later than `t`."""
        if self.keys.size == 0 or keys.size == 0:
            return np.zeros(keys.size, bool)
        pos = np.minimum(np.searchsorted(self.keys, keys), self.keys.size - 1)
        return (self.keys[pos] == keys) & (self.times[pos] > t)

    @staticmethod
    def build(keys: np.ndarray, times: np.ndarray) -> RemovalTable:
        """The table of (key, time) records: the latest time per key."""
        if keys.size == 0:
            return RemovalTable(np.zeros(0, np.int64), np.zeros(0, np.float64))
        order = np.lexsort((times, keys))  # by key, then time: the last record of a key is its latest
        k, t = keys[order], times[order]
        last = np.flatnonzero(np.r_[k[1:] != k[:-1], True])
        return RemovalTable(k[last], t[last])


class RemovalLog:
    """The removal records of a memory (see the module docstring)."""

    FOLD_EVERY = 32  # pruned observations whose records wait before one fold (a fold sorts the whole table)

    def __init__(self) -> None:
        self._by_obs: dict[int, tuple[float, np.ndarray]] = {}
        self._pending: list[tuple[float, np.ndarray]] = []  # records of pruned observations not folded yet
        self._oldest_stored: float | None = None
        self._folded = RemovalTable.build(np.zeros(0, np.int64), np.zeros(0))

    def __len__(self) -> int:
        held = [k for _, k in self._by_obs.values()] + [k for _, k in self._pending]
        return sum(k.size for k in held) + int(self._folded.keys.size)

    def record(self, obs_id: int, t: float, keys: np.ndarray) -> None:
        """Remember that observation `obs_id` (time `t`) removed the voxels with these keys (added to any earlier
        record of the same observation)."""
        if keys.size == 0:
            return
        keys = np.asarray(keys, np.int64)
        if obs_id in self._by_obs:
            keys = np.concatenate([self._by_obs[obs_id][1], keys])
        self._by_obs[obs_id] = (float(t), keys)

    def drop(self, obs_ids: set[int]) -> None:
        """Forget the records of these (stored) observations: a refresh re-runs their removal."""
        for oid in obs_ids:
            self._by_obs.pop(oid, None)

    def fold(self, pruned: list[int], oldest_stored: float | None) -> None:
        """Fold the records of pruned observations into the per-cell table; forget records older than
        `oldest_stored` (the time of the oldest observation still stored; None: nothing is stored).

        The fold itself waits until `FOLD_EVERY` pruned observations are pending (the records stay in use)."""
        for oid in pruned:
            rec = self._by_obs.pop(oid, None)
            if rec is not None:
                self._pending.append(rec)
        self._oldest_stored = oldest_stored
        if len(self._pending) >= self.FOLD_EVERY:
            self._fold_pending()

    def _fold_pending(self) -> None:
        keys = [self._folded.keys, *(k for _, k in self._pending)]
        times = [self._folded.times, *(np.full(k.size, t) for t, k in self._pending)]
        self._pending = []
        table = RemovalTable.build(np.concatenate(keys), np.concatenate(times))
        if self._oldest_stored is None:
            table = RemovalTable.build(np.zeros(0, np.int64), np.zeros(0))
        else:
            useful = table.times > self._oldest_stored
            table = RemovalTable(table.keys[useful], table.times[useful])
        self._folded = table

    def table(self) -> RemovalTable:
        """The latest removal time per cell over every record."""
        records = [*self._by_obs.values(), *self._pending]
        keys = [self._folded.keys, *(k for _, k in records)]
        times = [self._folded.times, *(np.full(k.size, t) for t, k in records)]
        return RemovalTable.build(np.concatenate(keys), np.concatenate(times))

    def nbytes(self) -> int:
        """Bytes held by the records."""
        per_obs = sum(k.nbytes + 16 for _, k in [*self._by_obs.values(), *self._pending])
        return int(per_obs + self._folded.keys.nbytes + self._folded.times.nbytes)

    # ---------------------------------------------------------------- snapshot support
    def state(self) -> dict[str, np.ndarray]:
        """The records as flat arrays (for snapshots; pending records are folded first)."""
        if self._pending:
            self._fold_pending()
        ids = np.array(list(self._by_obs), np.int64)
        times = np.array([t for t, _ in self._by_obs.values()], np.float64)
        sizes = np.array([k.size for _, k in self._by_obs.values()], np.int64)
        keys = np.concatenate([k for _, k in self._by_obs.values()]) if self._by_obs else np.zeros(0, np.int64)
        return {
            "obs": ids,
            "obs_time": times,
            "obs_size": sizes,
            "obs_keys": keys,
            "folded_keys": self._folded.keys,
            "folded_times": self._folded.times,
        }

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Replace the records with arrays written by `state`."""
        self._by_obs = {}
        offsets = np.concatenate([[0], np.cumsum(state["obs_size"])]).astype(np.int64)
        for i, oid in enumerate(state["obs"].tolist()):
            keys = np.array(state["obs_keys"][offsets[i] : offsets[i + 1]], np.int64)
            self._by_obs[int(oid)] = (float(state["obs_time"][i]), keys)
        self._folded = RemovalTable(np.array(state["folded_keys"], np.int64), np.array(state["folded_times"]))
