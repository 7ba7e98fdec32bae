"""Where runs execute: in this process, a local process pool, or Ray.

Every executor calls `execute` (one run, start to finish) and streams its records back to the
driver as they happen, through `events`: (record) for each trial and run record, or
("error", run_id, message) when a run crashed outside any planner call. Results do not depend
on the executor: a run's randomness comes only from its spec's seed.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import multiprocessing.connection as mp_connection
import pickle
import queue as queue_module
import tempfile
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

from crowdnav_bench.eval.spec import RunSpec

Event = dict[str, Any]
EXECUTORS = ("local", "ray")


def execute_iter(spec_dict: dict, record_to: str | None = None) -> Iterator[Event]:
    """Run one spec in the current process, yielding each record; a crash becomes an event.

    ``record_to`` names the run's rerun recording (``--record``), or None for no recording.
    """
    spec = RunSpec.from_dict(spec_dict)
    try:
        from crowdnav_bench.eval.protocol import iter_run

        recorder = None
        if record_to is not None:
            from crowdnav_bench.recorder import Recorder

            recorder = Recorder(record_to)
        yield from iter_run(spec, recorder=recorder)
    except Exception as exc:  # noqa: BLE001 - one broken run must not stop the sweep
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        yield {"type": "error", "run_id": spec.run_id, "message": last}


def execute(spec_dict: dict, emit: Callable[[Event], None], record_to: str | None = None) -> None:
    for event in execute_iter(spec_dict, record_to):
        emit(event)


RecordPaths = Mapping[str, str]  # run id -> recording file


def run_inline(specs: Sequence[RunSpec], record: RecordPaths | None = None) -> Iterator[Event]:
    """One run after another in this process (``--workers 1``), each record as it happens."""
    for spec in specs:
        yield from execute_iter(spec.to_dict(), (record or {}).get(spec.run_id))


# --------------------------------------------------------------------------- process pool
_RUN_DONE = {"type": "_run_done"}  # worker -> driver: ready for the next run (never yielded)


class _PoolWorker:
    """One spawned worker process and its own pipe, holding at most one run at a time.

    One pipe per worker, not a queue shared by all: a worker killed mid-write can only cut off
    a message on its own pipe, and the driver knows exactly which run it held.
    """

    def __init__(self, ctx) -> None:
        self.conn, child = ctx.Pipe()
        # spawn, not fork: a forked child would inherit the driver's thread pools (numba,
        # BLAS) and locks mid-state; a fresh interpreter per worker is the same everywhere.
        self.process = ctx.Process(target=_worker_main, args=(child,), daemon=True)
        self.process.start()
        child.close()
        self.spec: RunSpec | None = None

    def assign(self, spec: RunSpec, record: RecordPaths | None) -> None:
        self.spec = spec
        self.conn.send((spec.to_dict(), (record or {}).get(spec.run_id)))

    def stop(self) -> None:
        with contextlib.suppress(OSError):
            self.conn.send(None)
        self.process.join(timeout=5)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.conn.close()


def _worker_main(conn) -> None:
    while (task := conn.recv()) is not None:
        spec_dict, record_to = task
        execute(spec_dict, conn.send, record_to)
        conn.send(_RUN_DONE)


def run_pool(
    specs: Sequence[RunSpec], workers: int, record: RecordPaths | None = None
) -> Iterator[Event]:
    """Runs spread over ``workers`` spawned processes, each record streamed back as it happens.

    A worker process that dies (killed, out of memory) loses only the run it held: that run
    becomes an error event, a fresh worker takes its place and the sweep goes on.
    """
    ctx = mp.get_context("spawn")
    todo = list(reversed(specs))
    pool = [_PoolWorker(ctx) for _ in range(min(workers, len(specs)))]
    try:
        for worker in pool:
            worker.assign(todo.pop(), record)
        while any(w.spec is not None for w in pool):
            busy = {w.conn: w for w in pool if w.spec is not None}
            for conn in mp_connection.wait(list(busy), timeout=1.0):
                worker = busy[conn]
                try:
                    event = conn.recv()
                except (EOFError, OSError, pickle.UnpicklingError):
                    yield _worker_died(worker)
                    worker.stop()
                    pool[pool.index(worker)] = worker = _PoolWorker(ctx)
                    event = _RUN_DONE
                if event != _RUN_DONE:
                    yield event
                    continue
                worker.spec = None
                if todo:
                    worker.assign(todo.pop(), record)
    finally:
        for worker in pool:
            worker.stop()


def _worker_died(worker: _PoolWorker) -> Event:
    worker.process.join(timeout=5)
    code = worker.process.exitcode
    how = f"killed by signal {-code}" if code is not None and code < 0 else f"exit code {code}"
    return {
        "type": "error",
        "run_id": worker.spec.run_id,
        "message": f"the worker process running it died ({how})",
    }


def _drain(get, futures: dict, is_done, error_of) -> Iterator[Event]:
    """Yield queued events until every task has finished and the queue is empty."""
    pending = dict(futures)
    while pending:
        try:
            yield get(timeout=0.2)
            continue
        except queue_module.Empty:
            pass
        for task in [t for t in pending if is_done(t)]:
            spec = pending.pop(task)
            message = error_of(task)
            if message:  # the worker process itself died (killed, out of memory, ...)
                yield {"type": "error", "run_id": spec.run_id, "message": message}
    while True:  # records put just before the last task finished
        try:
            yield get(timeout=0.5)
        except queue_module.Empty:
            return


# --------------------------------------------------------------------------- ray
def ray_available() -> bool:
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


def run_ray(
    specs: Sequence[RunSpec],
    workers: int,
    address: str | None = None,
    record: RecordPaths | None = None,
) -> Iterator[Event]:
    """Runs as Ray tasks (one CPU each) on the cluster at ``address``, or on a Ray instance
    started on this machine with ``workers`` CPUs (Ray's old in-process ``local_mode`` is gone
    from Ray 2.x, so "local" means a single-node cluster that ends with the sweep)."""
    import ray
    from ray.util.queue import Empty, Queue

    started = not ray.is_initialized()
    if started:
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address:
            kwargs["address"] = address
        else:
            kwargs["num_cpus"] = workers
        # Ray puts the driver's working directory on every worker's sys.path; run from a
        # source checkout, that directory's crowdnav_bench/ would shadow the installed package
        # (which alone maps planners/ and baselines/ inside it). Start Ray from a neutral one.
        with contextlib.chdir(tempfile.gettempdir()):
            ray.init(**kwargs)
    try:
        q = Queue()
        task = ray.remote(num_cpus=1, max_retries=0)(_ray_task)
        # Recordings are written where each task runs: on a remote cluster, the workers' disks.
        refs = {task.remote(s.to_dict(), q, (record or {}).get(s.run_id)): s for s in specs}

        def get(timeout: float):
            try:
                return q.get(timeout=timeout)
            except Empty as exc:
                raise queue_module.Empty from exc

        def is_done(ref) -> bool:
            ready, _ = ray.wait([ref], timeout=0)
            return bool(ready)

        def error_of(ref) -> str | None:
            try:
                ray.get(ref)
            except Exception as exc:  # noqa: BLE001
                return f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
            return None

        yield from _drain(get, refs, is_done, error_of)
    finally:
        if started:
            ray.shutdown()


def _ray_task(spec_dict: dict, q, record_to: str | None) -> None:
    execute(spec_dict, q.put, record_to)
