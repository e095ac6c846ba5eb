"""Running a benchmark's independent trials in this process, in a pool of worker processes, or on a Ray cluster.

Each trial depends only on its spec, so `run_in_processes` gives what a serial run gives, in the order of the
specs. The workers are forked where the platform can: they start with this process's imports and models
(loading MiniLM takes about 20 s). A forked child must not enter torch's OpenMP thread pool that the parent
started (it hangs, seen here), so each worker computes with one thread, as torch's own DataLoader workers do.
Elsewhere, spawn.
"""

from __future__ import annotations

import multiprocessing
import os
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


def _call_on_ray(run: Callable[[Any, Any], Any], spec: Any, run_tree: Any) -> Any:
    _one_thread()
    return run(spec, run_tree)


def run_on_ray(
    run: Callable[[S, Any], R], specs: Sequence[S], run_tree: Any, address: str, jobs: int = 2
) -> Iterator[R]:
    """``run(spec, run_tree)`` for every spec as tasks on a Ray cluster, in the order of `specs`.

    Each trial depends only on its spec, so the results are those of a serial run. Ray's usage statistics are
    off, and a local instance (`address` "local") binds to 127.0.0.1 with `jobs` CPUs and a small object store.

    Args:
        run: a module-level trial function (pickled to the workers).
        specs: the trials.
        run_tree: the engine's tree runner, handed to every trial.
        address: "local" for a Ray instance on this machine, else an existing cluster's address ("host:6379",
            "ray://host:10001").
        jobs: CPUs of a local instance.

    Raises:
        ImportError: Ray is not installed (``pip install -e .[ray]``).
        ConnectionError: no cluster answers at `address`.
    """
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    import ray

    started_here = not ray.is_initialized()
    if started_here:
        if address == "local":
            ray.init(
                num_cpus=jobs,
                include_dashboard=False,
                _node_ip_address="127.0.0.1",
                object_store_memory=256 * 1024 * 1024,
                log_to_driver=False,
            )
        else:
            ray.init(address=address, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(_call_on_ray)
        futures = [task.remote(run, spec, run_tree) for spec in specs]
        for future in futures:
            yield ray.get(future)
    finally:
        if started_here:
            ray.shutdown()


__all__ = ["run_in_processes", "run_on_ray", "trial_sim_seed"]
