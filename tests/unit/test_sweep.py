"""rotorlab.sweep: executors agree, failures and divergence are statuses, paths are validated, cache, cancel.

Cheap analyses only (modal at rest, static sag, a 20 ms transient at a coarse step) on the paper 001 preset.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import threading

import numpy as np
import pytest
import xarray as xr

from rotorlab._sweep_run import STATUS_NAMES, open_executor
from rotorlab.analyses.drives import ConstantSpeed, SpeedRamp
from rotorlab.metrics import FinalSpeed, MaxDeflection, NaturalFrequency, OrderAmplitude, PeakAmplitude
from rotorlab.study import (
    ModalAnalysis,
    StaticAnalysis,
    SweepPathError,
    TransientAnalysis,
    build_case,
    load_base,
    sweep,
    write_study,
)

PRESET = "paper001_fe_rotor"
OK, FAILED, DIVERGED, CANCELLED = (STATUS_NAMES.index(s) for s in ("ok", "failed", "diverged", "cancelled"))
SUPPORT_K = "bearing.*.kxx,bearing.*.kyy"
MODAL = ModalAnalysis(speed=0.0, n_modes=4)
MODAL_METRICS = [NaturalFrequency(mode=0, name="f0"), NaturalFrequency(mode=2, name="f2")]
# A negative support stiffness is refused by load_rotor: that case must fail and the others run.
MIXED_GRID = {SUPPORT_K: [5e4, -1.0, 3e5], "bearing.*.cxx,bearing.*.cyy": [0.0, 50.0]}


def _modal_study(executor: object) -> xr.Dataset:
    return sweep(PRESET, MIXED_GRID, MODAL, MODAL_METRICS, executor=executor)


@pytest.fixture(scope="module")
def serial() -> xr.Dataset:
    return _modal_study("serial")


def _assert_same(a: xr.Dataset, b: xr.Dataset) -> None:
    """Identical metric arrays (NaN in the same places) and statuses: the same function on the same inputs."""
    for name in ("f0", "f2", "status"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
    assert a["message"].values.tolist() == b["message"].values.tolist()


def test_serial_study_is_labelled_with_units(serial: xr.Dataset) -> None:
    assert serial["f0"].dims == (SUPPORT_K, "bearing.*.cxx,bearing.*.cyy")
    assert serial[SUPPORT_K].attrs["units"] == "N/m"
    assert serial["f0"].attrs["units"] == "rad/s"
    assert serial["status"].attrs["flag_meanings"] == "ok failed diverged cancelled"


def test_failed_case_is_reported_and_does_not_abort(serial: xr.Dataset) -> None:
    status = serial["status"].values
    assert np.all(status[1] == FAILED) and np.all(status[[0, 2]] == OK)
    assert all("bearing[0].kxx" in m for m in serial["message"].values[1])
    assert np.all(np.isnan(serial["f0"].values[1])) and np.all(np.isfinite(serial["f0"].values[[0, 2]]))
    # stiffer supports raise the lowest frequency: the values sit on the right coordinates
    assert np.all(serial["f0"].values[2] > serial["f0"].values[0])


def test_processes_give_identical_arrays(serial: xr.Dataset) -> None:
    _assert_same(serial, _modal_study(2))


def test_own_worker_processes_run_single_threaded_blas(monkeypatch) -> None:
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    pool, close = open_executor(2)
    try:
        assert pool.submit(os.getenv, "OPENBLAS_NUM_THREADS").result() == "1"
    finally:
        close()
    assert "OPENBLAS_NUM_THREADS" not in os.environ  # this process is left as it was


def test_dask_local_cluster_gives_identical_arrays(serial: xr.Dataset) -> None:
    distributed = pytest.importorskip("distributed")
    # in-process cluster: inproc:// transport (no socket opened), one worker thread, no dashboard
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    try:
        with distributed.Client(cluster) as client:
            _assert_same(serial, _modal_study(client))
        _assert_same(serial, _modal_study(cluster.scheduler_address))  # sweep opens and closes its own client
    finally:
        cluster.close()


class _DeadWorkers(cf.Executor):
    """Every task is lost, as when a worker process dies."""

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def]
        fut: cf.Future[object] = cf.Future()
        fut.set_exception(RuntimeError("worker died"))
        return fut


def test_lost_tasks_fail_their_cases_without_aborting() -> None:
    ds = sweep(PRESET, {SUPPORT_K: [5e4, 1e5]}, MODAL, MODAL_METRICS, executor=_DeadWorkers())
    assert ds["status"].values.tolist() == [FAILED, FAILED]
    assert all(m == "executor: RuntimeError: worker died" for m in ds["message"].values)


def test_invalid_analysis_option_fails_only_that_case() -> None:
    ramp = TransientAnalysis(drive=SpeedRamp(start_speed=0.0, end_speed=10.0, acceleration=1.0), time_step=1e-3)
    ds = sweep(PRESET, {"drive.acceleration": [-1.0]}, ramp, [PeakAmplitude()])
    assert ds["status"].values.tolist() == [FAILED]
    assert "acceleration" in str(ds["message"].values[0])
    assert ds["drive.acceleration"].attrs["units"] == "rad/s^2"  # from the SpeedRamp docstring


def test_swept_acceleration_sets_the_ramp_duration() -> None:
    """Without a duration the run lasts the ramp, so every case ends at the end speed, whatever its rate."""
    ramp = TransientAnalysis(drive=SpeedRamp(start_speed=0.0, end_speed=20.0, acceleration=100.0),
                             time_step=2e-3, nodes=(6,))  # fmt: skip
    ds = sweep(PRESET, {"drive.acceleration": [100.0, 200.0]}, ramp, [FinalSpeed()])
    assert ds["status"].values.tolist() == [OK, OK]
    np.testing.assert_allclose(ds["final_speed"].values, 20.0, rtol=1e-12)


def test_diverging_run_is_reported_as_diverged() -> None:
    """A displacement limit below the static sag (~1e-4 m) stops the run at its first step: status diverged."""
    spec = TransientAnalysis(drive=ConstantSpeed(speed=50.0), duration=0.02, time_step=1e-3, nodes=(6,))
    ds = sweep(PRESET, {"analysis.max_displacement": [1e-9, 1.0]}, spec, [PeakAmplitude(node=6)])
    assert ds["status"].values.tolist() == [DIVERGED, OK]
    assert np.isnan(ds["peak_amplitude"].values[0]) and ds["peak_amplitude"].values[1] > 0.0


@pytest.mark.parametrize(
    ("key", "fragment"),
    [
        ("bearings.0.kxx", "unknown table 'bearings'"),
        ("bearing.2.kxx", "index '2'"),
        ("bearing.0.stiffness", "unknown key 'stiffness'"),
        ("bearing.kxx", "expected bearing.INDEX.KEY"),
        ("crack.depth_ratio", "no [crack] table"),
        ("materials.steel.density", "NAME in ['aluminium']"),
        ("drive.acceleration", "ModalAnalysis has no field 'drive'"),
        ("analysis.speeds", "ModalAnalysis has no field 'speeds'"),
        ("bearing.0.kxx,bearing.0.cxx", "different units"),
        ("bearing..kxx", "empty key"),
    ],
)
def test_paths_are_validated_with_the_path_named(key: str, fragment: str) -> None:
    with pytest.raises(SweepPathError) as info:
        sweep(PRESET, {key: [1.0]}, MODAL, MODAL_METRICS)
    assert fragment in str(info.value) and key.split(",")[-1] in str(info.value)


def test_wildcard_and_joined_paths_set_every_entry() -> None:
    rotor, spec = build_case(PRESET, {SUPPORT_K: 7e5, "analysis.speed": 12.0}, MODAL)
    assert [(b["kxx"], b["kyy"]) for b in rotor["bearing"]] == [(7e5, 7e5), (7e5, 7e5)]
    assert spec == ModalAnalysis(speed=12.0, n_modes=4)
    assert load_base(PRESET)["bearing"][0]["kxx"] == 1e5  # the base is not mutated


def test_explicit_case_list_runs_along_a_case_dimension() -> None:
    cases = [{"bearing.0.kxx": 5e4, "bearing.1.kxx": 5e4}, {"bearing.0.kxx": 5e4, "bearing.1.kxx": 2e5}]
    ds = sweep(PRESET, cases, StaticAnalysis(), [MaxDeflection()])
    assert ds["max_deflection"].dims == ("case",) and ds["bearing.1.kxx"].values.tolist() == [5e4, 2e5]
    # a stiffer right support lowers the largest sag
    assert ds["max_deflection"].values[1] < ds["max_deflection"].values[0]


def test_cache_serves_a_rerun_and_computes_only_new_cases(tmp_path, monkeypatch) -> None:
    grid = {SUPPORT_K: [5e4, 1e5]}
    first = sweep(PRESET, grid, MODAL, MODAL_METRICS, cache_dir=tmp_path)
    again = sweep(PRESET, grid, MODAL, MODAL_METRICS, cache_dir=tmp_path)
    assert first["from_cache"].values.tolist() == [0, 0] and again["from_cache"].values.tolist() == [1, 1]
    np.testing.assert_array_equal(first["f0"].values, again["f0"].values)
    extended = sweep(PRESET, {SUPPORT_K: [5e4, 1e5, 2e5]}, MODAL, MODAL_METRICS, cache_dir=tmp_path)
    assert extended["from_cache"].values.tolist() == [1, 1, 0]
    # a different code version misses the cache
    monkeypatch.setattr("rotorlab._sweep_run.code_version", lambda: "other")
    changed = sweep(PRESET, grid, MODAL, MODAL_METRICS, cache_dir=tmp_path)
    assert changed["from_cache"].values.tolist() == [0, 0]


def test_failed_cases_are_not_cached(tmp_path) -> None:
    grid = {SUPPORT_K: [-1.0]}
    sweep(PRESET, grid, MODAL, MODAL_METRICS, cache_dir=tmp_path)
    assert sweep(PRESET, grid, MODAL, MODAL_METRICS, cache_dir=tmp_path)["from_cache"].values.tolist() == [0]


@pytest.mark.parametrize("executor", ["serial", 2])
def test_progress_and_cancel(executor: object) -> None:
    calls: list[tuple[int, int]] = []
    stop = threading.Event()

    def progress(done: int, total: int) -> None:
        calls.append((done, total))
        if done >= 1:
            stop.set()

    n = 40  # far more cases than can finish between two polls of cancel (0.1 s), even on a loaded machine
    grid = {SUPPORT_K: np.linspace(5e4, 3e5, n)}
    ds = sweep(PRESET, grid, MODAL, MODAL_METRICS, executor=executor, progress=progress, cancel=stop.is_set)
    status = ds["status"].values
    assert calls[0] == (0, n) and all(t == n for _, t in calls)
    assert np.sum(status == OK) >= 1 and np.sum(status == CANCELLED) >= n // 2
    assert np.sum(status == OK) + np.sum(status == CANCELLED) == n


def test_full_progress_reaches_the_total() -> None:
    calls: list[tuple[int, int]] = []
    sweep(PRESET, {SUPPORT_K: [5e4, 1e5, 2e5]}, MODAL, MODAL_METRICS, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(0, 3), (1, 3), (2, 3), (3, 3)]


def test_netcdf_and_csv_round_trip(serial: xr.Dataset, tmp_path) -> None:
    back = xr.open_dataset(write_study(serial, tmp_path / "study.nc"), engine="scipy")
    np.testing.assert_array_equal(back["f0"].values, serial["f0"].values)
    assert back["status"].values.tolist() == serial["status"].values.tolist()
    assert back["message"].values.tolist() == serial["message"].values.tolist()
    assert back[SUPPORT_K].attrs["units"] == "N/m"
    back.close()
    lines = write_study(serial, tmp_path / "study.csv").read_text().splitlines()
    assert lines[0].startswith('"bearing.*.kxx,bearing.*.kyy [N/m]"') and len(lines) == 1 + serial["status"].size
    assert sum(",failed," in line for line in lines) == 2
    with pytest.raises(ValueError, match=".nc or .csv"):
        write_study(serial, tmp_path / "study.txt")


def test_metric_names_must_be_distinct() -> None:
    with pytest.raises(ValueError, match="distinct"):
        sweep(PRESET, {SUPPORT_K: [1e5]}, MODAL, [NaturalFrequency(), NaturalFrequency()])


def test_floquet_depth_by_speed_map_matches_run_stability_map() -> None:
    """One case per (depth, speed): the swept map equals run_stability_map's own grid, entry by entry."""
    from rotorlab.analyses.stability import run_stability_map
    from rotorlab.io import load_rotor
    from rotorlab.metrics import GrowthRate, SpectralRadius, Stable
    from rotorlab.study import FloquetAnalysis

    base = load_base(PRESET)
    base["crack"] = {"position": 0.6, "depth_ratio": 0.2, "model": "open"}
    depths, speeds = [0.1, 0.4], [50.0, 160.0, 330.0]
    metrics = [SpectralRadius(), GrowthRate(), Stable()]
    ds = sweep(base, {"crack.depth_ratio": depths, "analysis.speed": speeds}, FloquetAnalysis(speed=1.0), metrics)
    direct = run_stability_map(load_rotor(base), speeds, depths)
    np.testing.assert_array_equal(ds["spectral_radius"].values, direct.spectral_radius)
    np.testing.assert_array_equal(ds["growth_rate"].values, direct.growth_rate)
    np.testing.assert_array_equal(ds["stable"].values, ~direct.unstable)
    assert ds["growth_rate"].attrs["units"] == "1/s" and ds["crack.depth_ratio"].attrs["units"] == "-"
    # without a crack the case fails with a message, the study does not
    intact = sweep(PRESET, {"analysis.speed": [50.0]}, FloquetAnalysis(speed=1.0), metrics)
    assert intact["status"].values.tolist() == [FAILED] and "[crack]" in str(intact["message"].values[0])


def test_rotorlab_sweep_is_the_function_whatever_was_imported_before() -> None:
    import rotorlab
    import rotorlab.study

    assert rotorlab.sweep is rotorlab.study.sweep is sweep


def test_swept_crack_depth_reaches_the_run_as_a_breathing_crack() -> None:
    """A Mayes crack at 80 rad/s (near half the first critical, 166 rad/s): the 2X response grows with depth and
    every run stays bounded (the Floquet map is stable there; a crack counted twice, frozen in the assembled
    stiffness and breathing on top, made the deeper cases diverge)."""
    base = load_base(PRESET)
    base["crack"] = {"position": 0.6, "depth_ratio": 0.2, "model": "mayes"}
    spec = TransientAnalysis(drive=ConstantSpeed(speed=80.0), duration=1.0, time_step=5e-4, nodes=(6,))
    metrics = [OrderAmplitude(order=2, node=6, speed=80.0)]
    ds = sweep(base, {"crack.depth_ratio": [0.05, 0.3, 0.5]}, spec, metrics)
    assert ds["status"].values.tolist() == [OK, OK, OK]
    assert np.all(np.diff(ds["amplitude_2x"].values) > 0.0)
