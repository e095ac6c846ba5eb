"""The removal records: latest time per cell, dropped per observation, folded once pruned, forgotten when useless."""

from __future__ import annotations

import numpy as np

from memory.removals import RemovalLog


def keys(*values: int) -> np.ndarray:
    return np.array(values, np.int64)


def test_the_table_gives_the_latest_removal_per_cell() -> None:
    log = RemovalLog()
    log.record(1, 1.0, keys(10, 11))
    log.record(2, 2.0, keys(11, 12))
    log.record(2, 2.0, keys(13))  # a second record of the same observation adds to it
    table = log.table()
    assert table.keys.tolist() == [10, 11, 12, 13] and table.times.tolist() == [1.0, 2.0, 2.0, 2.0]
    assert table.removed_after(keys(10, 11, 14), 1.5).tolist() == [False, True, False]
    log.drop({2})  # a refresh re-runs observation 2's removal
    assert log.table().keys.tolist() == [10, 11]


def test_pruned_records_are_folded_and_old_ones_forgotten() -> None:
    log = RemovalLog()
    for i in range(RemovalLog.FOLD_EVERY):
        log.record(i, float(i), keys(100 + i, 5))
    log.fold(list(range(RemovalLog.FOLD_EVERY - 1)), oldest_stored=3.0)
    assert len(log.table().keys) == RemovalLog.FOLD_EVERY + 1  # pending records still count
    log.fold([RemovalLog.FOLD_EVERY - 1], oldest_stored=3.0)  # the fold runs now
    table = log.table()
    assert 100 not in table.keys and 103 not in table.keys and 104 in table.keys  # at or before 3.0: useless
    assert table.times[table.keys.tolist().index(5)] == RemovalLog.FOLD_EVERY - 1  # the latest of cell 5
    log.drop({4})  # folded records belong to no stored observation any more
    assert 104 in log.table().keys
    back = RemovalLog()
    back.load_state(log.state())
    assert np.array_equal(back.table().keys, log.table().keys)
