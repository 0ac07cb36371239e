"""Running the cases of a study: the worker function, the on-disk cache and the executors.

:func:`run_case` is a module-level function of picklable arguments, so it runs unchanged in this process, in a
``ProcessPoolExecutor`` with the ``spawn`` start method, or on a Dask worker. It never raises: an exception or a
diverged integration becomes the case's status. Warnings raised in a case are recorded into its message under
one fixed filter ("always"), so the outcome does not depend on the caller's warning filters (a test run with
``filterwarnings = error`` and a worker process give the same answer). ``warnings.catch_warnings`` is not
thread-safe: with a threaded Dask worker several cases may interleave their filters, which changes only the
recorded messages.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import hashlib
import json
import math
import multiprocessing
import os
import time
import warnings
from collections.abc import Callable, Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import rotorlab
from rotorlab.io import load_rotor

__all__ = ["STATUS_NAMES", "CaseJob", "CaseOutcome", "run_case", "case_key", "code_version", "execute", "process_pool"]

STATUS_NAMES = ("ok", "failed", "diverged", "cancelled")
"""Status codes of a case: index 0 ok, 1 failed (exception), 2 diverged, 3 cancelled (not run)."""
OK, FAILED, DIVERGED, CANCELLED = range(4)
#: Seconds between two checks of the cancel callback while waiting for workers.
POLL_INTERVAL = 0.1
#: Environment of the worker processes that ``sweep`` starts itself (as Dask's nanny does): the cases already
#: run in parallel, and on the small FE matrices one BLAS thread per worker is faster (1.5x per paper 001
#: run-up on this 2-CPU machine, measured with and without these variables).
WORKER_ENVIRON = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

Progress = Callable[[int, int], None]
Cancel = Callable[[], bool]


@dataclasses.dataclass(frozen=True, slots=True)
class CaseJob:
    """One case: the rotor description (TOML schema), the analysis spec and the metrics."""

    rotor: dict[str, Any]
    analysis: Any
    metrics: tuple[Any, ...]


@dataclasses.dataclass(frozen=True, slots=True)
class CaseOutcome:
    """Status code (index into ``STATUS_NAMES``), message, one value per metric, compute time [s]."""

    status: int
    message: str
    values: tuple[float, ...]
    elapsed: float


def _warning_text(caught: list[warnings.WarningMessage]) -> str:
    texts = dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught)
    return "; ".join(texts)


def _evaluate(job: CaseJob) -> tuple[int, str, tuple[float, ...]]:
    nan = tuple(math.nan for _ in job.metrics)
    try:
        result = job.analysis.run(load_rotor(job.rotor))
        reason = job.analysis.divergence(result)
    except Exception as exc:  # a failed case never aborts the study
        return FAILED, f"{type(exc).__name__}: {exc}", nan
    if reason is not None:
        return DIVERGED, str(reason), nan
    values = []
    for metric in job.metrics:
        try:
            values.append(float(metric(result)))
        except Exception as exc:
            return FAILED, f"metric {metric.name!r}: {type(exc).__name__}: {exc}", nan
    return OK, "", tuple(values)


def run_case(job: CaseJob) -> CaseOutcome:
    """Run one case and extract its metrics; never raises.

    Parameters
    ----------
    job : CaseJob
        Rotor description, analysis spec and metrics.

    Returns
    -------
    CaseOutcome
    """
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        status, message, values = _evaluate(job)
    noted = _warning_text(caught)
    if noted:
        message = f"{message}; {noted}" if message else noted
    return CaseOutcome(status=status, message=message, values=values, elapsed=time.perf_counter() - start)


def describe(obj: Any) -> Any:
    """A JSON-able description of specs, metrics and rotor documents (the type name of each dataclass)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {"__type__": f"{type(obj).__module__}.{type(obj).__qualname__}"}
        out.update({f.name: describe(getattr(obj, f.name)) for f in dataclasses.fields(obj)})
        return out
    if isinstance(obj, dict):
        return {str(k): describe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [describe(v) for v in obj]
    if hasattr(obj, "tolist"):
        return obj.tolist()
    return obj


@lru_cache(maxsize=1)
def code_version() -> str:
    """Version of rotorlab plus a hash of its Python sources: a code change invalidates cached cases."""
    digest = hashlib.sha256(rotorlab.__version__.encode())
    root = Path(rotorlab.__file__).parent
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return f"{rotorlab.__version__}+{digest.hexdigest()[:16]}"


def case_key(job: CaseJob) -> str:
    """SHA-256 of (rotor, analysis, metrics, code version) of a case."""
    payload = {"case": describe(job), "code": code_version()}
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


def cache_load(directory: Path, key: str, n_metrics: int) -> CaseOutcome | None:
    """The cached outcome of a case, or None."""
    path = directory / f"{key}.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        values = tuple(float(v) for v in data["values"])
        outcome = CaseOutcome(status=int(data["status"]), message=str(data["message"]), values=values,
                              elapsed=float(data["elapsed"]))  # fmt: skip
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return outcome if len(outcome.values) == n_metrics else None


def cache_store(directory: Path, key: str, outcome: CaseOutcome) -> None:
    """Store an outcome (atomic rename). Failed and cancelled cases are not stored: they are re-tried."""
    if outcome.status not in (OK, DIVERGED):
        return
    directory.mkdir(parents=True, exist_ok=True)
    tmp = directory / f".{key}.{os.getpid()}.tmp"
    tmp.write_text(json.dumps(dataclasses.asdict(outcome)), encoding="utf-8")
    os.replace(tmp, directory / f"{key}.json")


def _is_dask_client(obj: object) -> bool:
    return type(obj).__module__.split(".")[0] == "distributed" and hasattr(obj, "get_executor")


def process_pool(workers: int) -> cf.ProcessPoolExecutor:
    """``workers`` spawned processes, started now with one BLAS/OpenMP thread each (``WORKER_ENVIRON``).

    The variables are set in this process only while the workers start (a child inherits the environment at
    spawn) and only where the user has not set them; the numerical libraries read them once, at import.
    """
    saved = {key: os.environ.get(key) for key in WORKER_ENVIRON}
    os.environ.update({key: value for key, value in WORKER_ENVIRON.items() if saved[key] is None})
    try:
        pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
        cf.wait([pool.submit(os.getpid) for _ in range(workers)])  # each submit starts one more worker
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
    return pool


def open_executor(executor: Any) -> tuple[cf.Executor, Callable[[], None]]:
    """A concurrent.futures executor for ``executor`` and the function that releases what was opened here."""
    if executor == "processes" or (isinstance(executor, int) and not isinstance(executor, bool) and executor > 0):
        pool = process_pool(os.cpu_count() or 1 if executor == "processes" else int(executor))
        return pool, lambda: pool.shutdown(wait=True, cancel_futures=True)
    if isinstance(executor, cf.Executor):
        return executor, lambda: None
    if _is_dask_client(executor):
        return executor.get_executor(pure=False), lambda: None
    if isinstance(executor, str):
        from distributed import Client

        client = Client(executor)  # type: ignore[no-untyped-call]
        return client.get_executor(pure=False), client.close  # type: ignore[no-untyped-call]
    raise ValueError(
        "executor must be 'serial', 'processes', a number of processes, a concurrent.futures.Executor, "
        f"a dask.distributed Client or a scheduler address, got {executor!r}"
    )


def _serial(jobs: Sequence[CaseJob], done: Callable[[int, CaseOutcome], None], cancel: Cancel | None) -> None:
    for i, job in enumerate(jobs):
        if cancel is not None and cancel():
            return
        done(i, run_case(job))


def _outcome(fut: cf.Future[CaseOutcome], job: CaseJob) -> CaseOutcome:
    """The future's outcome; an executor failure (a worker that died, a lost Dask task) fails only that case."""
    try:
        return fut.result()
    except Exception as exc:
        nan = tuple(math.nan for _ in job.metrics)
        return CaseOutcome(status=FAILED, message=f"executor: {type(exc).__name__}: {exc}", values=nan, elapsed=0.0)


def _parallel(
    jobs: Sequence[CaseJob], pool: cf.Executor, done: Callable[[int, CaseOutcome], None], cancel: Cancel | None
) -> None:
    futures = {pool.submit(run_case, job): i for i, job in enumerate(jobs)}
    pending = set(futures)
    while pending:
        finished, pending = cf.wait(pending, timeout=POLL_INTERVAL, return_when=cf.FIRST_COMPLETED)
        for fut in finished:
            if not fut.cancelled():
                done(futures[fut], _outcome(fut, jobs[futures[fut]]))
        if cancel is not None and cancel():
            for fut in pending:
                fut.cancel()
            return


def execute(
    jobs: Sequence[CaseJob],
    executor: Any,
    *,
    done: Callable[[int, CaseOutcome], None],
    cancel: Cancel | None,
) -> None:
    """Run ``jobs`` on ``executor``, calling ``done(index, outcome)`` as each finishes (in this thread)."""
    if not jobs:
        return
    if executor == "serial":
        _serial(jobs, done, cancel)
        return
    pool, close = open_executor(executor)
    try:
        _parallel(jobs, pool, done, cancel)
    finally:
        close()
