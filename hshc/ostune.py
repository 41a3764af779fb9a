"""Operating-system settings, in one place: the allocator, thread counts, helper processes.

Every knob hshc turns on the machine it runs on is here, with the measurement that made
it worth turning; the modules that need one import it from here (issue 23):

- :func:`keep_freed_memory`: glibc's mmap and trim thresholds (``hshc`` commands);
- :data:`WRITER_THREADS`, :data:`READ_THREADS`: threads of the output writers and of the
  large-file reader;
- :func:`ray_threads` / :func:`one_ray_thread`: PyBullet's ray-cast threads (a campaign's
  workers share the cores);
- :data:`DASK_WORKER_CONFIG`: the settings of a campaign's embedded Dask workers;
- :func:`helper_context`: how the plot helper processes are started.

This module imports nothing of hshc, so any layer may use it.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from typing import Any

__all__ = [
    "keep_freed_memory",
    "WRITER_THREADS",
    "READ_THREADS",
    "RAY_THREADS_ENV",
    "ray_threads",
    "one_ray_thread",
    "DASK_WORKER_CONFIG",
    "helper_context",
]


def keep_freed_memory() -> None:
    """Let glibc keep freed large blocks for reuse instead of returning them to the OS.

    The engine and the writers allocate large numpy temporaries over and over (a BFS
    level, a chunk of text); by default each one above 128 KiB-32 MiB is a fresh
    ``mmap``, so every page is faulted in again, which at TL(10,2) costs seconds.  With
    a high mmap threshold and no trimming the freed memory is reused; the peak hardly
    moves (it is the live data that sets it).  Elsewhere than glibc: nothing happens.
    """
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        libc = ctypes.CDLL("libc.so.6")
        libc.mallopt(-3, 1 << 30)  # M_MMAP_THRESHOLD: blocks up to 1 GiB from the heap
        libc.mallopt(-1, (1 << 31) - 1)  # M_TRIM_THRESHOLD: keep the heap's free top
    except (OSError, AttributeError):
        pass


#: Files of one output set are written by this many threads (streamed writers spend
#: their time in numpy, which releases the GIL).
WRITER_THREADS = 2

#: Threads of the array reader of anonymous automata for large files.
READ_THREADS = min(os.cpu_count() or 1, 2)

#: The environment variable that sets PyBullet's ray-cast threads.
RAY_THREADS_ENV = "HSHC_RAY_THREADS"


def ray_threads() -> int:
    """Threads for a lidar's ray casts: ``HSHC_RAY_THREADS`` (default 1; 0: all cores).

    One thread by default: a scan of a few hundred beams is done in well under a
    millisecond, and with ``numThreads=0`` PyBullet hands it to worker threads that, on
    a loaded machine, the calling thread waits for while they are descheduled (case 1:
    1.45-2.16 s of wall against 0.22 s of CPU in the casts).

    Examples
    --------
    >>> ray_threads() >= 0
    True
    """
    try:
        return max(int(os.environ.get(RAY_THREADS_ENV, "1")), 0)
    except ValueError:
        return 1


def one_ray_thread() -> None:
    """A campaign worker's setting: one ray-cast thread (the workers share the cores)."""
    os.environ[RAY_THREADS_ENV] = "1"


#: Worker settings of a campaign's embedded Dask LocalCluster.  A run is one long
#: pure-Python task, and every periodic callback of a worker's event loop takes the GIL
#: from it: no statistical profiler (it samples the run's stack every 10 ms), no GIL
#: monitor, the event-loop tick every 1 s (20 ms by default) and the system and memory
#: monitors every 1-5 s (0.1-0.5 s).  Measured on 6 runs of case 1 on one worker, twice:
#: 17.6 and 15.4 s of runs against 19.5 and 17.9 s with Dask's defaults (the same runs
#: in a plain loop: 17.1 and 18.2 s).  Dask also starts its workers with
#: ``MALLOC_TRIM_THRESHOLD_=65536`` (freed memory goes back to the OS at once, which
#: also turns off glibc's adaptive mmap threshold): a run then takes twice the page
#: faults of the same run in a plain process (10.7 k against 5.4 k for a run of case 1)
#: and more system time, so the workers keep glibc's defaults, as ``hshc simulate`` does.
DASK_WORKER_CONFIG: dict[str, Any] = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def helper_context() -> Any:
    """The multiprocessing context of the plot helpers: ``fork`` where there is one
    (started before any simulator or thread exists, a child is up in milliseconds),
    else ``spawn``.  The helpers run at the parent's priority: once the run ends their
    plots are the critical path."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")
