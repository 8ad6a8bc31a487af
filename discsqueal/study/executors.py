"""Where study tasks run: in this process, in local worker processes, or on a Dask cluster.

This is the one module that imports ``dask.distributed``, and only inside
:class:`DaskExecutor`; the rest of discsqueal runs without it.  Every executor
has the same small interface: :meth:`run` submits ``fn(item)`` for every item
and yields ``(index, result)`` pairs as tasks finish, an exception object in
place of the result for a task that failed outside the sample's own error
handling (a lost worker, say).  The runner orders results by sample index, so
numbers never depend on the executor or on completion order.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Iterator, Sequence

from ..errors import InputError, OptionalDependencyError, ParameterError


class SerialExecutor:
    """Run tasks one after the other in this process (debugging, counting)."""

    name = "serial"
    workers = 1

    def run(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        for i, item in enumerate(items):
            try:
                yield i, fn(item)
            except Exception as exc:  # noqa: BLE001 - reported to the runner as a lost task
                yield i, exc

    def terminate(self) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self) -> "SerialExecutor":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _noop(i: int) -> int:
    return i


#: How often (s) a local worker checks that its driver is still alive.
PARENT_POLL_S = 0.5


def _watch_parent(driver: int, every: float = PARENT_POLL_S) -> None:
    """End this process as soon as the driver ``driver`` is gone (killed by any signal, kill -9 included).

    A worker busy in an FE solve never reads its task queue, so it would not
    notice the pipe's EOF; a daemon thread polls the parent pid instead (when
    the driver dies the worker is re-parented and ``getppid`` changes).
    """
    import threading
    import time

    def watch() -> None:
        while True:
            if os.getppid() != driver:
                os._exit(70)
            time.sleep(every)

    threading.Thread(target=watch, name="discsqueal-parent-watch", daemon=True).start()


def _worker_init(driver: int) -> None:
    """Workers leave Ctrl-C to the driver, which journals, stops them and exits; and die with the driver."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _watch_parent(driver)


def _ignore_sigint() -> None:  # kept for callers of the old initializer
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalExecutor(SerialExecutor):
    """A pool of local worker processes (:class:`concurrent.futures.ProcessPoolExecutor`).

    Parameters
    ----------
    workers
        Number of processes, >= 1 (default: the number of CPUs).
    context
        Multiprocessing start method, ``"spawn"`` (default) or ``"forkserver"``;
        never ``"fork"``, which copies gmsh's and BLAS's state into children.
    blas_threads
        BLAS/OpenMP threads per worker (default 1, for results identical across executors),
        set through ``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS`` and
        ``MKL_NUM_THREADS`` unless they are set already; as Dask's nanny does,
        so that workers do not oversubscribe the cores.
    """

    name = "local"

    def __init__(self, workers: int | None = None, context: str = "spawn", blas_threads: int | None = None) -> None:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        n = (os.cpu_count() or 1) if workers is None else workers
        if n < 1:
            raise ParameterError("workers", n, "", ">= 1")
        if context not in ("spawn", "forkserver"):
            raise ParameterError("context", context, "", "'spawn' or 'forkserver'")
        self.workers = n
        # one BLAS thread per worker by default, as Dask's nanny does: threaded BLAS can change
        # the last bits of a result with the thread count, and a study must give the same
        # numbers whatever the executor and the number of workers
        threads = str(blas_threads or 1)
        names = [k for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS") if k not in os.environ]
        try:  # the children inherit the environment when they start: start them all now
            os.environ.update({k: threads for k in names})
            self._pool = ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context(context),
                                             initializer=_worker_init, initargs=(os.getpid(),))
            list(self._pool.map(_noop, range(n)))
        finally:
            for k in names:
                os.environ.pop(k, None)

    def run(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        from concurrent.futures import as_completed

        futures = {self._pool.submit(fn, item): i for i, item in enumerate(items)}
        try:
            for fut in as_completed(futures):
                exc = fut.exception()
                yield futures[fut], (exc if exc is not None else fut.result())
        finally:
            for fut in futures:
                fut.cancel()

    def terminate(self) -> None:
        """Stop the workers now (after Ctrl-C: the journal already holds every finished sample)."""
        for proc in list((getattr(self._pool, "_processes", None) or {}).values()):
            proc.terminate()

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __exit__(self, exc_type: type | None, *exc: object) -> None:
        if exc_type is not None and issubclass(exc_type, KeyboardInterrupt):
            self.terminate()
        self.close()


#: Seconds to wait for a Dask scheduler (and for its scheduler file to appear).
CONNECT_TIMEOUT_S = 30.0
#: Seconds to wait for a first worker to join the scheduler.
WORKER_TIMEOUT = 30.0


def _connect(Client: Any, address: str | None, scheduler_file: str | None, timeout: float) -> Any:
    """A :class:`distributed.Client`, or one line saying why not (bad address, unreachable, no scheduler file)."""
    import json
    import time

    if scheduler_file is not None:
        flag = f"--scheduler-file {scheduler_file}"
        end = time.monotonic() + timeout
        while not os.path.isfile(scheduler_file):  # dask would wait for ever
            if time.monotonic() >= end:
                raise InputError(f"{flag}: no such file after waiting {timeout:g} s (start the scheduler with "
                                 f"'dask scheduler --scheduler-file {scheduler_file}')")
            time.sleep(0.2)
        try:
            with open(scheduler_file, encoding="utf-8") as fh:
                info = json.load(fh)
            target = info["address"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise InputError(f"{flag}: not a Dask scheduler file ({type(e).__name__}: {e})") from None
    else:
        flag, target = f"--scheduler {address}", address
    start = ("start a scheduler and a worker first: `dask scheduler` (prints its address, default "
             "tcp://127.0.0.1:8786), then `dask worker ADDRESS` in another shell or on another machine")
    import logging

    quiet = logging.getLogger("distributed")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)  # its connection retries are not the user's business
    try:
        client = Client(address=target, timeout=f"{timeout:g}s")
    except (OSError, ValueError, TypeError, TimeoutError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise InputError(f"{flag}: cannot connect to the Dask scheduler: {msg[:120]}; {start}") from None
    finally:
        quiet.setLevel(level)
    try:
        client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
    except (TimeoutError, OSError):
        client.close()
        raise InputError(f"{flag}: the scheduler has no worker after {WORKER_TIMEOUT:g} s; {start}") from None
    return client


class DaskExecutor(SerialExecutor):
    """Tasks on a Dask distributed cluster.

    Parameters
    ----------
    address
        Scheduler address (``"tcp://10.0.0.5:8786"``).
    scheduler_file
        Scheduler file written by ``dask scheduler --scheduler-file PATH``.
    client
        An existing :class:`distributed.Client` (not closed by :meth:`close`).

    Raises
    ------
    OptionalDependencyError
        ``dask.distributed`` is not installed.
    """

    name = "dask"

    def __init__(self, address: str | None = None, scheduler_file: str | None = None, client: Any = None,
                 timeout: float = CONNECT_TIMEOUT_S) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise OptionalDependencyError("dask[distributed]", "running a study on a Dask cluster") from None
        if client is None and (address is None) == (scheduler_file is None):
            raise ParameterError("scheduler", (address, scheduler_file), "", "exactly one of a scheduler address or a scheduler file")
        self._own = client is None
        self.client = client if client is not None else _connect(Client, address, scheduler_file, timeout)

    @property
    def workers(self) -> int:  # type: ignore[override]
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    def run(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        from distributed import as_completed

        futures = {self.client.submit(fn, item, pure=False): i for i, item in enumerate(items)}
        try:
            for fut in as_completed(list(futures)):
                try:
                    yield futures[fut], fut.result()
                except Exception as exc:  # noqa: BLE001 - a lost worker, a killed task
                    yield futures[fut], exc
        finally:
            for fut in futures:
                fut.cancel()

    def close(self) -> None:
        if self._own:
            self.client.close()




def make_executor(workers: int | None = None, scheduler: str | None = None, scheduler_file: str | None = None,
                  context: str = "spawn", timeout: float = CONNECT_TIMEOUT_S) -> SerialExecutor:
    """Dask when a scheduler address or file is given, else local processes (``workers=0``: this process)."""
    if scheduler is not None or scheduler_file is not None:
        return DaskExecutor(address=scheduler, scheduler_file=scheduler_file, timeout=timeout)
    if workers == 0:
        return SerialExecutor()
    return LocalExecutor(workers=workers, context=context)
