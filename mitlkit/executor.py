"""Where per-agent tasks run: in this process, on local processes, or on a Dask distributed cluster.

The decentralized abstraction's work splits into independent tasks, one per agent (its successor
cover for the next step, its moves with witnesses, ...). `AgentExecutor.map(fn, shared, items)`
runs `fn(shared, item)` for every item and returns the results in order; `shared` (the
`Abstraction`, say) is sent to each worker once, not once per task.

- `make_executor(None or "processes", jobs)`: a `concurrent.futures.ProcessPoolExecutor` with
  `jobs` workers (default: the machine's cores); with one job (or one core) tasks run in-process.
- `make_executor("serial")`: in this process (no pickling).
- `make_executor("dask://HOST:PORT")`: a `distributed.Client` connected to that scheduler (optional
  extra `mitlkit[dask]`); `shared` is scattered to every worker once per map.

Tasks and their arguments must pickle: module-level functions, scenarios, formulas and abstractions
do (an `Abstraction` drops its caches when pickled).

Examples:
    >>> with make_executor("serial") as ex:
    ...     ex.map(pow, 2, [1, 2, 3])
    [2, 4, 8]
"""
from __future__ import annotations

import abc
import os
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Callable, Iterable, Sequence

from .errors import InputError

__all__ = ["AgentExecutor", "SerialExecutor", "ProcessExecutor", "DaskExecutor", "make_executor"]

_SHARED: Any = None


def _set_shared(shared: Any) -> None:
    global _SHARED
    _SHARED = shared


def _call_shared(fn: Callable[[Any, Any], Any], item: Any) -> Any:
    return fn(_SHARED, item)


class AgentExecutor(abc.ABC):
    """Runs `fn(shared, item)` for many items; a context manager that releases its workers."""

    kind = "serial"
    workers = 1

    @abc.abstractmethod
    def map(self, fn: Callable[[Any, Any], Any], shared: Any, items: Iterable[Any]) -> list[Any]:
        """[fn(shared, item) for item in items], computed by this executor's workers."""

    def close(self) -> None:
        """Release the workers (none here)."""

    def __enter__(self) -> "AgentExecutor":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class SerialExecutor(AgentExecutor):
    """Every task in this process, in order."""

    def map(self, fn, shared, items):
        return [fn(shared, item) for item in items]


class ProcessExecutor(AgentExecutor):
    """Local worker processes; the pool is (re)started with `shared` installed in each worker."""

    kind = "processes"

    def __init__(self, jobs: int):
        self.workers = jobs
        self._pool: ProcessPoolExecutor | None = None
        self._shared_id: int | None = None

    def map(self, fn, shared, items):
        items = list(items)
        if len(items) <= 1:
            return [fn(shared, item) for item in items]
        if self._pool is None or self._shared_id != id(shared):
            self.close()
            self._pool = ProcessPoolExecutor(self.workers, initializer=_set_shared, initargs=(shared,))
            self._shared_id = id(shared)
        return list(self._pool.map(_call_shared, [fn] * len(items), items))

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None


class DaskExecutor(AgentExecutor):
    """Tasks on a Dask distributed cluster (`client`: a `distributed.Client`)."""

    kind = "dask"

    def __init__(self, client: Any, own_client: bool = False):
        self.client = client
        self._own = own_client
        self.workers = max(1, len(client.scheduler_info().get("workers", {})))

    def map(self, fn, shared, items):
        items = list(items)
        if not items:
            return []
        handle = self.client.scatter(shared, broadcast=True, hash=False)
        futures = [self.client.submit(fn, handle, item, pure=False) for item in items]
        return self.client.gather(futures)

    def close(self) -> None:
        if self._own:
            self.client.close()


def make_executor(spec: str | None = None, jobs: int | None = None) -> AgentExecutor:
    """The executor named by `--executor` (None/"processes", "serial", "dask://HOST:PORT") with `--jobs`.

    Raises:
        InputError: an unknown executor, jobs < 1, dask not installed or the scheduler unreachable.
    """
    if jobs is not None and jobs < 1:
        raise InputError("--jobs", f"must be a positive integer, got {jobs}")
    if spec is None or spec == "processes":
        n = jobs if jobs is not None else (os.cpu_count() or 1)
        return SerialExecutor() if n == 1 else ProcessExecutor(n)
    if spec == "serial":
        return SerialExecutor()
    if spec.startswith("dask://"):
        address = "tcp://" + spec[len("dask://"):]
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--executor", "the Dask executor needs the optional extra: pip install 'mitlkit[dask]'") from None
        try:
            client = Client(address, timeout="10s")
        except (OSError, TimeoutError) as e:
            raise InputError("--executor", f"cannot reach the Dask scheduler at {address}: {e}") from None
        return DaskExecutor(client, own_client=True)
    raise InputError("--executor", f"unknown executor {spec!r} (processes, serial, dask://HOST:PORT)")


def run_per_agent(executor: AgentExecutor | None, fn: Callable[[Any, Any], Any], shared: Any,
                  items: Sequence[Any]) -> list[Any]:
    """`executor.map(fn, shared, items)`, or in-process when `executor` is None."""
    return (executor or SerialExecutor()).map(fn, shared, items)
