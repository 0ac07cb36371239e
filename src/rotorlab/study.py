"""Parameter studies: run one analysis over a grid of rotor parameters and collect named scalar metrics.

``sweep(base, grid, analysis, metrics, *, executor=...)`` varies the parameters named by ``grid`` (paths in the
rotor-file schema of :mod:`rotorlab.io`, plus ``drive.*`` and ``analysis.*`` for the analysis options; see
:mod:`rotorlab._sweep_paths`), runs the analysis spec on each case and returns a labelled xarray ``Dataset``:
one dimension per grid key (full factorial) or one ``case`` dimension (explicit list of cases), one variable per
metric with its ``units``, and per case a ``status`` (ok / failed / diverged / cancelled, CF flag attributes)
with a ``message``. A failed case never aborts the study.

Executors: ``"serial"``; ``"processes"`` or an int ``n`` (a ``ProcessPoolExecutor`` with the ``spawn`` start method,
one process per CPU or ``n``); any ``concurrent.futures.Executor``; a ``dask.distributed.Client`` or a scheduler
address (``"tcp://host:8786"``). They run the same worker function on the same inputs, so they give the same
numbers. ``cache_dir`` stores each finished case under the SHA-256 of (case, code version): a re-run or an
extended grid computes only the new cases.

For a dashboard: ``progress(done, total)`` is called in the calling thread after every case, and ``cancel()``
is polled between cases; when it returns True the remaining cases are marked cancelled and the study returns
(cases already running on a process pool are waited for). Run ``sweep`` in a background thread to keep a UI
responsive.

Paper 001 (Mehralian, Firouz-Abadi & Yousefi), figures 5-6, is such a study: peak amplitude and passage of the
critical speed over support stiffness (``bearing.*.kxx,bearing.*.kyy``) and damping (``bearing.*.cxx,...``)::

    import threading
    import numpy as np
    from rotorlab.metrics import PeakAmplitude, PeakSpeed
    from rotorlab.study import UnbalanceAnalysis, sweep

    grid = {"bearing.*.kxx,bearing.*.kyy": np.geomspace(5e4, 1e6, 20),     # [N/m]
            "bearing.*.cxx,bearing.*.cyy": np.geomspace(5.0, 500.0, 20)}   # [N s/m]
    spec = UnbalanceAnalysis(speeds=np.linspace(20.0, 470.0, 901))         # [rad/s]
    stop = threading.Event()                                               # a UI's "Cancel" sets it
    study = sweep("paper001_fe_rotor", grid, spec, [PeakAmplitude(node=6), PeakSpeed(node=6)],
                  executor=2, progress=lambda done, total: None, cancel=stop.is_set)
    study["peak_amplitude"].where(study["status"] == 0)                    # a 20 x 20 map [m]
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import tomllib
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import xarray as xr

from rotorlab._sweep_analyses import (
    Analysis,
    CampbellAnalysis,
    FloquetAnalysis,
    ModalAnalysis,
    StaticAnalysis,
    TransientAnalysis,
    UnbalanceAnalysis,
    as_analysis,
)
from rotorlab._sweep_paths import RotorPath, SweepPathError, apply_rotor, apply_spec, parse_key
from rotorlab._sweep_run import (
    FAILED,
    STATUS_NAMES,
    CaseJob,
    CaseOutcome,
    cache_load,
    cache_store,
    case_key,
    code_version,
    describe,
    execute,
)
from rotorlab.metrics import Metric

__all__ = [
    "STATUS_NAMES",
    "Analysis",
    "CampbellAnalysis",
    "FloquetAnalysis",
    "ModalAnalysis",
    "StaticAnalysis",
    "SweepPathError",
    "TransientAnalysis",
    "UnbalanceAnalysis",
    "as_analysis",
    "build_case",
    "load_base",
    "preset_path",
    "sweep",
    "write_study",
]

Grid = Mapping[str, npt.ArrayLike] | Sequence[Mapping[str, Any]]


def preset_path(name: str) -> Path:
    """Path of a preset rotor file of a source checkout (``assets/presets/NAME.toml``)."""
    path = Path(__file__).resolve().parents[2] / "assets" / "presets" / f"{Path(name).stem}.toml"
    if not path.is_file():
        raise ValueError(f"no preset named {name!r} (looked for assets/presets/{Path(name).stem}.toml)")
    return path


def load_base(base: Mapping[str, Any] | str | Path) -> dict[str, Any]:
    """The base rotor description as a dict: a mapping, a TOML file, or the name of a preset."""
    if isinstance(base, Mapping):
        doc: dict[str, Any] = json.loads(json.dumps(base))  # a plain deep copy, and proof that it is JSON-able
        return doc
    path = Path(base)
    if not path.is_file():
        path = preset_path(str(base))
    return tomllib.loads(path.read_text(encoding="utf-8"))


def _grid_cases(grid: Grid) -> tuple[list[str], list[np.ndarray[Any, Any]], list[tuple[Any, ...]], bool]:
    """(keys, coordinate values per key, one value tuple per case, factorial?)."""
    if isinstance(grid, Mapping):
        keys = list(grid)
        axes = [np.atleast_1d(np.asarray(grid[k])) for k in keys]
        for key, axis in zip(keys, axes, strict=True):
            if axis.ndim != 1 or axis.size == 0:
                raise SweepPathError(f"grid values of {key!r} must be a non-empty 1-D array")
        return keys, axes, list(itertools.product(*(a.tolist() for a in axes))), True
    cases = list(grid)
    if not cases or not all(isinstance(c, Mapping) for c in cases):
        raise SweepPathError("grid must be a mapping {path: values} or a non-empty list of {path: value} cases")
    keys = list(cases[0])
    for i, c in enumerate(cases):
        if list(c) != keys:
            raise SweepPathError(f"case {i} sets {sorted(c)}, case 0 sets {sorted(keys)}: every case sets the same")
    values = [tuple(c[k] for k in keys) for c in cases]
    return keys, [np.asarray([v[j] for v in values]) for j in range(len(keys))], values, False


def _job(
    base: dict[str, Any], paths: list[tuple[RotorPath, ...]], values: tuple[Any, ...], analysis: Analysis,
    metrics: tuple[Metric, ...],
) -> CaseJob:  # fmt: skip
    pairs = [(p, v) for group, v in zip(paths, values, strict=True) for p in group]
    rotor = apply_rotor(base, [(p, v) for p, v in pairs if p.root == "rotor"])
    spec = apply_spec(analysis, [(p, v) for p, v in pairs if p.root != "rotor"])
    return CaseJob(rotor=rotor, analysis=spec, metrics=metrics)


def build_case(
    base: Mapping[str, Any] | str | Path, assignment: Mapping[str, Any], analysis: Analysis
) -> tuple[dict[str, Any], Analysis]:
    """The rotor description and analysis spec of one case (e.g. to open a case of a study elsewhere).

    Parameters
    ----------
    base : mapping, str or Path
        Base rotor (dict, TOML path or preset name).
    assignment : mapping
        Grid key -> value of the case, in the keys' units.
    analysis : Analysis
        The study's analysis spec.

    Returns
    -------
    (dict, Analysis)
        Rotor description for :func:`rotorlab.io.load_rotor` and the spec with the case's options.
    """
    doc = load_base(base)
    paths = [parse_key(k, doc, analysis) for k in assignment]
    job = _job(doc, paths, tuple(assignment.values()), analysis, ())
    return job.rotor, job.analysis


def _check_metrics(metrics: Sequence[Metric], keys: list[str]) -> tuple[Metric, ...]:
    out = tuple(metrics)
    names = [m.name for m in out]
    if not out or len(set(names)) != len(names):
        raise ValueError(f"metrics must be a non-empty list of distinct names, got {names}")
    clash = set(names) & {*keys, "status", "message", "compute_time", "from_cache", "case"}
    if clash:
        raise ValueError(f"metric names {sorted(clash)} clash with the study's coordinates or variables")
    return out


def _prepare(
    base: dict[str, Any], keys: list[str], cases: list[tuple[Any, ...]], analysis: Analysis,
    metrics: tuple[Metric, ...],
) -> tuple[list[CaseJob | None], list[CaseOutcome | None]]:  # fmt: skip
    """Jobs per case; a case whose inputs are invalid (e.g. a negative acceleration) fails here."""
    paths = [parse_key(k, base, analysis) for k in keys]
    jobs: list[CaseJob | None] = []
    outcomes: list[CaseOutcome | None] = []
    for values in cases:
        try:
            jobs.append(_job(base, paths, values, analysis, metrics))
            outcomes.append(None)
        except ValueError as exc:
            jobs.append(None)
            nan = tuple(math.nan for _ in metrics)
            outcomes.append(CaseOutcome(status=FAILED, message=f"{type(exc).__name__}: {exc}", values=nan,
                                        elapsed=0.0))  # fmt: skip
    return jobs, outcomes


def _run_all(
    jobs: list[CaseJob | None], outcomes: list[CaseOutcome | None], executor: Any,
    cache_dir: Path | None, progress: Callable[[int, int], None] | None, cancel: Callable[[], bool] | None,
) -> list[bool]:  # fmt: skip
    """Fill ``outcomes`` from the cache and the executor; returns the from-cache flag per case."""
    n_metrics = len(next(j for j in jobs if j is not None).metrics) if any(jobs) else 0
    keys = [None if j is None or cache_dir is None else case_key(j) for j in jobs]
    cached = [False] * len(jobs)
    for i, key in enumerate(keys):
        if key is not None and cache_dir is not None:
            hit = cache_load(cache_dir, key, n_metrics)
            if hit is not None:
                outcomes[i], cached[i] = hit, True
    todo = [i for i, o in enumerate(outcomes) if o is None]
    total = len(jobs)
    count = [total - len(todo)]
    if progress is not None:
        progress(count[0], total)

    def done(k: int, outcome: CaseOutcome) -> None:
        i = todo[k]
        outcomes[i] = outcome
        key = keys[i]
        if cache_dir is not None and key is not None:
            cache_store(cache_dir, key, outcome)
        count[0] += 1
        if progress is not None:
            progress(count[0], total)

    execute([jobs[i] for i in todo], executor, done=done, cancel=cancel)  # type: ignore[misc]
    return cached


def _first_line(obj: object) -> str:
    return (type(obj).__doc__ or type(obj).__name__).strip().splitlines()[0]


def _dataset(
    keys: list[str], axes: list[np.ndarray[Any, Any]], factorial: bool, units: list[str],
    metrics: tuple[Metric, ...], outcomes: list[CaseOutcome], cached: list[bool],
) -> xr.Dataset:  # fmt: skip
    shape = tuple(a.size for a in axes) if factorial else (len(outcomes),)
    dims = tuple(keys) if factorial else ("case",)
    coords: dict[str, Any] = {}
    for key, axis, unit in zip(keys, axes, units, strict=True):
        coords[key] = ((key,) if factorial else ("case",), axis, {"units": unit, "long_name": key})
    if not factorial:
        coords["case"] = ("case", np.arange(len(outcomes)))
    values = np.array([o.values for o in outcomes], dtype=np.float64).reshape(*shape, len(metrics))
    data: dict[str, Any] = {}
    for j, m in enumerate(metrics):
        attrs = {"units": m.unit, "long_name": _first_line(m), "metric": json.dumps(describe(m))}
        data[m.name] = (dims, values[..., j], attrs)
    status = np.array([o.status for o in outcomes], dtype=np.int8).reshape(shape)
    flags = {"flag_values": np.arange(len(STATUS_NAMES), dtype=np.int8), "flag_meanings": " ".join(STATUS_NAMES)}
    data["status"] = (dims, status, {"long_name": "case status", **flags})
    data["message"] = (dims, np.array([o.message for o in outcomes], dtype=object).reshape(shape))
    data["compute_time"] = (dims, np.array([o.elapsed for o in outcomes]).reshape(shape), {"units": "s"})
    data["from_cache"] = (dims, np.array(cached, dtype=np.int8).reshape(shape), {"units": "-"})
    return xr.Dataset(data, coords=coords)


def sweep(
    base: Mapping[str, Any] | str | Path,
    grid: Grid,
    analysis: Analysis,
    metrics: Sequence[Metric],
    *,
    executor: Any = "serial",
    cache_dir: str | Path | None = None,
    progress: Callable[[int, int], None] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> xr.Dataset:
    """Run ``analysis`` on every case of ``grid`` and collect ``metrics`` in a labelled dataset.

    Parameters
    ----------
    base : mapping, str or Path
        Base rotor: a dict in the rotor-file schema, a TOML path, or a preset name (``"paper001_fe_rotor"``).
    grid : mapping or sequence of mappings
        ``{key: values}`` (full factorial, one dimension per key, in order) or ``[{key: value, ...}, ...]``
        (explicit cases along a ``case`` dimension). A key is a path or comma-joined paths receiving the same
        value (``"bearing.*.kxx,bearing.*.kyy"``); values are in the path's SI unit.
    analysis : Analysis
        Analysis spec (:class:`ModalAnalysis`, :class:`CampbellAnalysis`, :class:`UnbalanceAnalysis`,
        :class:`StaticAnalysis`, :class:`TransientAnalysis`, :class:`FloquetAnalysis`, or :func:`as_analysis`).
    metrics : sequence of Metric
        Scalar extractors (:mod:`rotorlab.metrics`) with distinct names.
    executor : str, int, concurrent.futures.Executor or dask.distributed.Client
        ``"serial"`` (default); ``"processes"`` (one spawned process per CPU) or an int, the number of
        spawned processes [-]; any executor; a Dask client; or a Dask scheduler address.
    cache_dir : str or Path, optional
        Directory of cached case outcomes (None: no cache).
    progress : callable, optional
        ``progress(done, total)`` after each case [-].
    cancel : callable, optional
        Polled between cases; True cancels the cases not yet started.

    Returns
    -------
    xarray.Dataset
        Metric variables (with ``units``), ``status`` (int8; ``flag_meanings`` "ok failed diverged
        cancelled"), ``message``, ``compute_time`` [s] and ``from_cache`` per case; attributes hold the base
        rotor, the analysis spec and the code version as JSON.

    Raises
    ------
    SweepPathError
        A grid key that names no parameter of the rotor file or of the analysis spec.
    """
    doc = load_base(base)
    keys, axes, cases, factorial = _grid_cases(grid)
    units = [parse_key(k, doc, analysis)[0].unit for k in keys]
    checked = _check_metrics(metrics, keys)
    jobs, outcomes = _prepare(doc, keys, cases, analysis, checked)
    directory = None if cache_dir is None else Path(cache_dir)
    cached = _run_all(jobs, outcomes, executor, directory, progress, cancel)
    nan = tuple(math.nan for _ in checked)
    final = [o or CaseOutcome(status=3, message="cancelled", values=nan, elapsed=0.0) for o in outcomes]
    ds = _dataset(keys, axes, factorial, units, checked, final, cached)
    ds.attrs.update(
        base_rotor=json.dumps(doc), analysis=json.dumps(describe(analysis)), code_version=code_version(),
        grid_keys=json.dumps(keys), layout="factorial" if factorial else "cases",
    )  # fmt: skip
    return ds


def _csv_rows(ds: xr.Dataset) -> tuple[list[str], list[list[Any]]]:
    keys: list[str] = json.loads(ds.attrs["grid_keys"])
    metrics = [n for n in ds.data_vars if n not in ("status", "message", "compute_time", "from_cache")]
    header = [f"{k} [{ds[k].attrs['units']}]" for k in keys] + [f"{m} [{ds[m].attrs['units']}]" for m in metrics]
    header += ["status", "message"]
    flat = ds.stack(_row=list(ds["status"].dims)) if ds["status"].ndim > 1 else ds
    rows = []
    for i in range(flat["status"].size):
        row = [flat[k].values.ravel()[i] for k in keys] + [float(flat[m].values.ravel()[i]) for m in metrics]
        row += [STATUS_NAMES[int(flat["status"].values.ravel()[i])], str(flat["message"].values.ravel()[i])]
        rows.append([v.item() if hasattr(v, "item") else v for v in row])
    return header, rows


def write_study(ds: xr.Dataset, path: str | Path) -> Path:
    """Write a study to NetCDF (``.nc``, xarray's scipy engine, NetCDF3) or to CSV (``.csv``, one row a case).

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`sweep`.
    path : str or Path
        Output file; the suffix chooses the format.

    Returns
    -------
    Path
    """
    out = Path(path)
    if out.suffix == ".nc":
        ds.to_netcdf(out, engine="scipy")
    elif out.suffix == ".csv":
        header, rows = _csv_rows(ds)
        with out.open("w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh, lineterminator="\n")
            writer.writerow(header)
            writer.writerows(rows)
    else:
        raise ValueError(f"output must end in .nc or .csv, got {out.name!r}")
    return out
