"""Monte Carlo runs and tuning evaluations on a Dask distributed cluster (``--scheduler``).

Each Monte Carlo run is a pure function of the spec, its scenario (seeded) and its index,
and each tuning candidate of the spec and its point x; the cluster computes exactly what
the local pool computes, and the results are placed by index, so a campaign on a cluster
is bit-identical to the same campaign run locally (same seed), on workers with the same
numerical stack (the same compiler for the C simulator, the same CasADi/numpy builds).

A worker designs the spec once per process (cached by the spec's JSON) and uses the
simulator library the client built when that path exists on the worker (a local
cluster, a shared file system); otherwise it compiles the same sources itself
(content-cached, so once per machine; the workers need a C compiler).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from dcarc_gen.errors import DcarcError

EXTRA = "cluster"
CONNECT_TIMEOUT = 30.0  # seconds to reach the scheduler
CHUNK = 64  # Monte Carlo runs per task: small against a 10^5-run campaign, large against
#             the scheduler's per-task overhead (about a millisecond)


class ClusterError(DcarcError):
    """``--scheduler`` was given but no Dask distributed client can be had."""


def require() -> None:
    """Raise :class:`ClusterError` naming the extra when ``dask.distributed`` is missing."""
    try:
        import distributed  # noqa: F401
    except ImportError as exc:
        raise ClusterError(
            f"--scheduler needs dask.distributed, which is not installed: "
            f"pip install 'dcarc-gen[{EXTRA}]' (or pip install 'dask[distributed]')") from exc


def client(address: str) -> Any:
    """A ``dask.distributed.Client`` connected to the scheduler at ``address``.

    Raises
    ------
    ClusterError
        When ``dask.distributed`` is not installed (naming the extra that brings it)
        or the scheduler cannot be reached.
    """
    require()
    from distributed import Client

    try:
        return Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClusterError(f"--scheduler {address}: cannot reach a Dask scheduler there "
                           f"({exc})") from exc


# ------------------------------------------------------------ Monte Carlo

_LOCK = threading.Lock()
_DESIGNS: dict[str, Any] = {}
_LIBS: dict[tuple[str, str], Path] = {}


def _worker_design(spec_json: str) -> Any:
    from dcarc_gen.design.pipeline import design as make_design
    from dcarc_gen.spec.schema import Spec

    with _LOCK:  # a threaded worker designs once, not once per thread
        if spec_json not in _DESIGNS:
            _DESIGNS[spec_json] = make_design(Spec.model_validate_json(spec_json))
        return _DESIGNS[spec_json]


def _worker_lib(spec_json: str, lib: str) -> Path:
    from dcarc_gen.verify import simulate

    with _LOCK:
        key = (spec_json, lib)
        if key not in _LIBS:
            if Path(lib).is_file():
                _LIBS[key] = Path(lib)
            else:
                d = _DESIGNS[spec_json]
                _LIBS[key] = simulate.build_simulator(
                    d, (None, None) if d.backstepping is not None else None)
        return _LIBS[key]


def run_chunk(chunk: list[tuple[str, int]], spec_json: str, lib: str) -> list[tuple[int, Any]]:
    """Run Monte Carlo tasks ``(scenario JSON, index)`` on a worker: ``[(index, RunResult)]``."""
    from dcarc_gen.spec.scenario import Scenario
    from dcarc_gen.verify.harness import run_one

    d = _worker_design(spec_json)
    path = _worker_lib(spec_json, lib)
    out = []
    for sc_json, index in chunk:
        _, _, r = run_one(d, Scenario.model_validate_json(sc_json), index, "c", path)
        r.signals = {}
        out.append((index, r))
    return out


def map_runs(address: str, tasks: list[tuple[str, int]], spec_json: str, lib: str,
             done: Callable[[int], None]) -> list[Any]:
    """The results of the Monte Carlo ``tasks`` computed on the cluster, by index.

    ``done(k)`` is called as chunks of k runs complete (the progress bar).
    """
    from distributed import as_completed

    results: list[Any] = [None] * len(tasks)
    chunks = [tasks[i:i + CHUNK] for i in range(0, len(tasks), CHUNK)]
    with client(address) as c:
        futures = c.map(run_chunk, chunks, spec_json=spec_json, lib=lib, pure=False)
        for fut in as_completed(futures):
            part = fut.result()
            for index, r in part:
                results[index] = r
            done(len(part))
    return results


# ------------------------------------------------------------- tuning


class TuneMap:
    """A map for scipy's ``differential_evolution(workers=...)`` that evaluates on a cluster.

    ``evaluate(x)`` (a pure function, picklable) runs on the workers for each point of a
    generation not in ``cache`` (keyed by ``key(x)``); the objective ``func`` then runs
    here, reading the cache, so its side effects (history, cache) stay in this process
    and the search takes exactly the steps of the local run.
    """

    def __init__(self, address: str, evaluate: Callable[[Any], Any], key: Callable[[Any], Any],
                 cache: dict) -> None:
        self._client = client(address)
        self._evaluate = evaluate
        self._key = key
        self._cache = cache

    def __call__(self, func: Callable[[Any], float], points: Iterable[Any]) -> list[float]:
        xs = list(points)
        todo: dict[Any, Any] = {}
        for x in xs:
            k = self._key(x)
            if k not in self._cache and k not in todo:
                todo[k] = x
        if todo:
            futures = self._client.map(self._evaluate, list(todo.values()), pure=False)
            for k, cand in zip(todo, self._client.gather(futures)):
                self._cache[k] = cand
        return [func(x) for x in xs]

    def close(self) -> None:
        self._client.close()
