"""Run a list of points: serially in this process, on a dask.distributed LocalCluster on this machine
(processes = cores, bound to 127.0.0.1), or on an existing cluster (``scheduler`` address). Points go in batches
(one task per batch, :func:`crane_sweep.point.run_points`); rows come back as batches finish and are handed to
``on_rows`` (the caller journals them, so a Ctrl-C loses nothing that finished). Each point is seeded from its own
inputs, so the rows do not depend on where or in which batch a point ran.

The code a worker runs is the installed project on that worker (``crane_sweep`` and the packages it uses must
be importable there: start ``dask worker`` from a shell where the workspace is sourced).
"""
from __future__ import annotations

import os
import signal
import sys
import time
from typing import Callable, Iterable

from .point import PointSpec, run_points

#: dask settings of the LocalCluster the sweep starts (a cluster of your own keeps its own; the README gives the
#: environment variables). The closed loop is pure CPU; on a 2-core machine every periodic callback of the
#: scheduler, the nannies and the workers takes from it. Measured (docs/performance.md "Sweep on Dask"): the
#: worker's statistical profiler (a stack sample every 10 ms) cost 35-50 ms of the worker's CPU per point; the
#: event-loop tick every 20 ms (only a watchdog for "event loop unresponsive" warnings) was most of an idle
#: cluster's 52 ms/s in the client process and ~20 ms/s per worker. Neither changes what a task computes.
LOCAL_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,  # the dashboard's Profile tab stays empty
    "distributed.admin.tick.interval": "1s",  # default 20 ms; the blocked-loop warning limit stays 3 s
    "distributed.admin.system-monitor.interval": "5s",  # default 500 ms (the dashboard's system plots)
    "distributed.worker.memory.monitor-interval": "1s",  # default 100 ms (the nanny's memory-limit check)
}


def batches(specs: list[PointSpec], size: int) -> list[list[PointSpec]]:
    size = max(1, int(size))
    return [specs[i:i + size] for i in range(0, len(specs), size)]


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, unit="pt", disable=not enabled, dynamic_ncols=True, smoothing=0.1,
                file=sys.stderr, bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}<{remaining}, "
                                            "{rate_fmt}]")


class Cluster:
    """A dask client on a LocalCluster (``scheduler`` None) or on the scheduler at ``scheduler``; a context
    manager that closes what it started."""

    def __init__(self, scheduler: str | None = None, workers: int | None = None, dashboard: bool = True,
                 quiet: bool = False) -> None:
        import dask
        from distributed import Client, LocalCluster

        self.cluster = None
        if scheduler:
            self.client = Client(scheduler, timeout="30s")
        else:
            n = workers or os.cpu_count() or 1
            # SIGINT ignored while the cluster starts: the worker processes inherit the ignored disposition, so a
            # Ctrl-C on the terminal (sent to the whole process group) reaches only this process, which cancels the
            # tasks and closes the cluster in order (one pressed during the few seconds of the start is dropped)
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
            try:
                # scheduler, nannies and client read the settings when created; each nanny hands them to its
                # worker process (also to a restarted one)
                with dask.config.set(LOCAL_CLUSTER_CONFIG):
                    self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                                host="127.0.0.1",
                                                dashboard_address="127.0.0.1:0" if dashboard else None,
                                                worker_dashboard_address=None, silence_logs=40)
                    self.client = Client(self.cluster)
            finally:
                signal.signal(signal.SIGINT, previous)
        if not quiet:
            link = self.client.dashboard_link if dashboard or scheduler else "(disabled)"
            n = len(self.client.scheduler_info(n_workers=-1).get("workers", {}))
            print(f"sweep: dask scheduler {self.client.scheduler.address}, {n} workers, dashboard {link}",
                  file=sys.stderr, flush=True)

    def __enter__(self) -> "Cluster":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        try:
            self.client.close(timeout=10)
        except Exception:  # noqa: BLE001 - closing after an interrupt: the cluster still gets closed below
            pass
        finally:
            if self.cluster is not None:
                self.cluster.close(timeout=10)


def run_serial(specs: list[PointSpec], batch_size: int, on_rows: Callable[[list[dict]], None],
               progress: bool = False) -> None:
    with _progress(len(specs), progress) as bar:
        for b in batches(specs, batch_size):
            rows = run_points(b)
            on_rows(rows)
            bar.update(len(rows))


def run_dask(cluster: Cluster, specs: list[PointSpec], batch_size: int, on_rows: Callable[[list[dict]], None],
             progress: bool = False) -> None:
    """Submit every batch and collect as they finish. On KeyboardInterrupt the pending tasks are cancelled
    before it propagates."""
    from distributed import as_completed

    parts = batches(specs, batch_size)
    futures = cluster.client.map(run_points, parts, pure=False)
    try:
        with _progress(len(specs), progress) as bar:
            for fut in as_completed(futures):
                rows = fut.result()
                on_rows(rows)
                bar.update(len(rows))
    except BaseException:
        cluster.client.cancel(futures, force=True)
        raise


def run(specs: list[PointSpec], on_rows: Callable[[list[dict]], None], *, serial: bool = False,
        scheduler: str | None = None, workers: int | None = None, batch_size: int = 4, progress: bool = False,
        dashboard: bool = True) -> float:
    """Run ``specs``; returns the wall time (s). ``scheduler`` (or DASK_SCHEDULER_ADDRESS) joins that cluster."""
    t0 = time.perf_counter()
    scheduler = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    if not specs:
        return 0.0
    if serial:
        run_serial(specs, batch_size, on_rows, progress)
    else:
        with Cluster(scheduler, workers, dashboard) as cluster:
            run_dask(cluster, specs, batch_size, on_rows, progress)
    return time.perf_counter() - t0


def collect(specs: Iterable[PointSpec], **kw) -> list[dict]:
    """:func:`run` returning the rows in the order of ``specs``."""
    specs = list(specs)
    rows: dict[str, dict] = {}
    run(specs, lambda rs: rows.update({r["point_id"]: r for r in rs}), **kw)
    return [rows[s.point_id] for s in specs if s.point_id in rows]
