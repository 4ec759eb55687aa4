"""Where the composed episodes run: in this process, in ``--workers`` processes, or as Ray tasks.

Whatever the engine, every episode's line is the same (``ComposedRunner`` makes each episode depend
on its own seed only) and reaches ``emit`` in this process as soon as its worker reports it, so a
run killed at any moment loses only the episodes in flight (a Ray task reports when it ends, so
there the episodes of the tasks in flight). Workers use one torch thread and one Taichi thread
each: the cores are the parallelism (Taichi's caster would otherwise start a thread per core in
every worker: with 2 workers on 2 cores, the 11-camera cast plus observation took 50-53 ms a step in
each against 32-36 ms with one thread each, measured side by side on the 2-core VM).
"""

from __future__ import annotations

import multiprocessing as mp
import queue as queue_mod
import traceback
from pathlib import Path

from vilabot_warp.errors import UserError


def _save_trace(trace, trace_dir: Path | None):
    if trace is None or trace_dir is None:
        return None
    path = trace_dir / f"{trace.task}_{trace.scene}_{trace.episode:04d}.npz"
    trace.save(path)
    return str(path)


def _one_thread_each(settings) -> None:
    """A worker's share of the cores: one torch thread, and one Taichi thread where the run casts
    with Taichi on the CPU (``init_taichi`` keeps its first call's thread count)."""
    import torch

    torch.set_num_threads(1)
    if settings.caster_backend in ("auto", "taichi"):
        from vilabot_warp.sensors.taichi_backend import init_taichi

        init_taichi("cpu", cpu_threads=1)


def _worker(settings, episodes, plans, trace_keys, trace_dir, out, cursors=None) -> None:
    from vilabot_warp.eval.composed_eval import run_episodes

    _one_thread_each(settings)
    try:
        run_episodes(settings, episodes, plans, trace_keys,
                     lambda record, trace: out.put(("record", record, _save_trace(trace, trace_dir))), cursors)
        out.put(("done", None, None))
    except Exception as error:  # noqa: BLE001 (reported to the driver, which says it in one line)
        out.put(("error", f"{type(error).__name__}: {error}\n{traceback.format_exc()}", None))


def run_local(settings, episodes, plans, trace_keys, trace_dir, emit) -> None:
    """In this process, with one torch thread as the workers: the batch's tensors are small, and a
    second thread spinning for them on a busy machine made the observation step 17x slower (5.6 ms
    against 97 ms for 11 envs, measured with other jobs on the 2 cores)."""
    import torch

    from vilabot_warp.eval.composed_eval import run_episodes

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        run_episodes(settings, episodes, plans, trace_keys,
                     lambda record, trace: emit(record, _save_trace(trace, trace_dir)))
    finally:
        torch.set_num_threads(before)


def run_processes(settings, episodes, plans, trace_keys, trace_dir, emit, workers: int) -> None:
    """In ``workers`` spawned processes that take the episodes from one shared queue per home, so
    that they end together. (A fixed share each, every w-th episode, left one core idle at the end
    while the other worker ran on.)"""
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    # One cursor per home the episodes visit, indexed as ``run_episodes`` renumbers those homes.
    cursors = ctx.Array("q", len({ep.home for ep in episodes}))
    procs = []
    for _ in range(min(workers, len(episodes))):
        p = ctx.Process(target=_worker, args=(settings, episodes, plans, trace_keys, trace_dir, out, cursors),
                        daemon=True)
        p.start()
        procs.append(p)
    running = len(procs)
    try:
        while running:
            try:
                kind, payload, trace = out.get(timeout=5.0)
            except queue_mod.Empty:
                if not any(p.is_alive() for p in procs):
                    raise UserError("a worker process died without a word (out of memory?)") from None
                continue
            if kind == "record":
                emit(payload, trace)
            elif kind == "done":
                running -= 1
            else:
                raise UserError(f"a worker failed: {payload.splitlines()[0]}")
    finally:
        for p in procs:
            p.join(timeout=5)
            if p.is_alive():  # only after an error: a worker still running is stopped
                p.terminate()
                p.join(timeout=5)
        out.close()
        out.join_thread()


def _ray_chunk(settings, episodes, plans, trace_keys, trace_dir):
    from vilabot_warp.eval.composed_eval import run_episodes

    _one_thread_each(settings)
    done = []
    run_episodes(settings, episodes, plans, trace_keys,
                 lambda record, trace: done.append((record, _save_trace(trace, trace_dir))))
    return done


def run_ray(settings, episodes, plans, trace_keys, trace_dir, emit, address: str, workers: int) -> None:
    """As Ray tasks on the cluster at ``address`` (``local``: start one here with ``workers`` CPUs)."""
    try:
        import ray
    except ImportError as error:
        raise UserError("--ray-address needs Ray: pip install 'ray[default]' (an optional extra)") from error
    if address == "local":
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, ignore_reinit_error=True)
    else:
        try:
            ray.init(address=address, log_to_driver=False, ignore_reinit_error=True)
        except Exception as error:
            raise UserError(f"cannot reach the Ray cluster at {address}: {error}") from error
    remote = ray.remote(num_cpus=1)(_ray_chunk)
    # More tasks than workers, so a kill loses little and the cluster stays busy.
    n_chunks = max(1, min(len(episodes), 4 * workers))
    futures = []
    for c in range(n_chunks):
        share = episodes[c::n_chunks]
        futures.append(remote.remote(settings, share, {ep.key: plans[ep.key] for ep in share}, trace_keys, trace_dir))
    try:
        while futures:
            ready, futures = ray.wait(futures, num_returns=1)
            for record, trace in ray.get(ready[0]):
                emit(record, trace)
    finally:
        if address == "local":
            ray.shutdown()
