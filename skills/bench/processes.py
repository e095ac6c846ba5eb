"""Running a benchmark's independent trials in this process or in a pool of worker processes.

Each trial depends only on its spec, so `run_in_processes` gives what a serial run gives, in the order of the
specs. The workers are forked where the platform can: they start with this process's imports and models
(loading MiniLM takes about 20 s). A forked child must not enter torch's OpenMP thread pool that the parent
started (it hangs, seen here), so each worker computes with one thread, as torch's own DataLoader workers do.
Elsewhere, spawn.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, TypeVar

S = TypeVar("S")
R = TypeVar("R")


def trial_sim_seed(seed: int, index: int) -> int:
    """The simulator's seed of a benchmark's trial: fixed by the benchmark's seed and the trial's number alone, so
    that a trial runs the same world whichever other trials, scenes or configurations run beside it."""
    return seed * 1000 + index


def _one_thread() -> None:
    import torch

    torch.set_num_threads(1)


def _call(job: tuple[Callable[[Any, Any], Any], Any, Any]) -> Any:
    run, spec, run_tree = job
    return run(spec, run_tree)


def run_in_processes(run: Callable[[S, Any], R], specs: Sequence[S], run_tree: Any, jobs: int) -> Iterator[R]:
    """``run(spec, run_tree)`` for every spec, in order, from this process (`jobs` 1) or from `jobs` processes.

    Args:
        run: a module-level trial function (the processes receive it by name).
        specs: the trials.
        run_tree: the engine's tree runner, handed to every trial.
        jobs: processes.
    """
    if jobs <= 1:
        for spec in specs:
            yield run(spec, run_tree)
        return
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_one_thread) as pool:
        yield from pool.map(_call, [(run, spec, run_tree) for spec in specs])


__all__ = ["run_in_processes", "trial_sim_seed"]
