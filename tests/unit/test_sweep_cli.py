"""``rotorlab sweep``: NetCDF and CSV output, the progress bar on stderr, the cache, and errors as messages."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from rotorlab._sweep_cli import parse_range
from rotorlab.cli import main

PRESET = str(Path(__file__).resolve().parents[2] / "assets" / "presets" / "paper001_fe_rotor.toml")
GRID = "bearing.*.kxx,bearing.*.kyy=5e4:3e5:3"
ARGS = ["sweep", PRESET, "--grid", GRID, "--speeds", "100:300:201", "--metric", "peak_speed:node=6"]


def test_netcdf_study_with_progress_bar(tmp_path, capsys) -> None:
    out = tmp_path / "study.nc"
    assert main([*ARGS, "--metric", "peak_amplitude:node=6", "--out", str(out)], out=io.StringIO()) == 0
    err = capsys.readouterr().err
    assert "3/3 cases" in err and "3 ok, 0 failed" in err
    with xr.open_dataset(out, engine="scipy") as ds:
        k = ds["bearing.*.kxx,bearing.*.kyy"]
        assert k.values.tolist() == [5e4, 1.75e5, 3e5] and k.attrs["units"] == "N/m"
        assert np.all(np.diff(ds["peak_speed"].values) > 0.0)  # the critical speed rises with the stiffness
        assert ds["peak_amplitude"].attrs["units"] == "m"


def test_csv_study_and_cache(tmp_path, capsys) -> None:
    out, cache = tmp_path / "study.csv", tmp_path / "cache"
    for _ in range(2):
        assert main([*ARGS, "--grid", "bearing.0.cxx=20:40:2:log", "--out", str(out), "--cache", str(cache)]) == 0
    err = capsys.readouterr().err
    assert "(0 from cache)" in err and "(6 from cache)" in err
    rows = list(csv.reader(io.StringIO(out.read_text())))
    assert rows[0] == ["bearing.*.kxx,bearing.*.kyy [N/m]", "bearing.0.cxx [N s/m]", "peak_speed [rad/s]",
                       "status", "message"]  # fmt: skip
    assert len(rows) == 7 and {r[3] for r in rows[1:]} == {"ok"}


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--grid", "bearing.7.kxx=1:2:2"], "bearing.7.kxx"),
        (["--grid", "bearing.0.kxx"], "--grid must be PATH=START:STOP:N"),
        (["--grid", "bearing.0.kxx=1:2:x"], "--grid bearing.0.kxx must be"),
        (["--metric", "nonsense"], "unknown metric 'nonsense'"),
    ],
)
def test_bad_input_is_a_message_not_a_traceback(tmp_path, capsys, extra: list[str], fragment: str) -> None:
    assert main([*ARGS, *extra, "--out", str(tmp_path / "s.nc")]) == 2
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err


def test_bad_output_suffix(tmp_path, capsys) -> None:
    assert main([*ARGS, "--out", str(tmp_path / "s.txt")]) == 2
    assert ".nc or .csv" in capsys.readouterr().err


def test_parse_range() -> None:
    np.testing.assert_array_equal(parse_range("1:3:3", "x"), [1.0, 2.0, 3.0])
    np.testing.assert_allclose(parse_range("1:100:3:log", "x"), [1.0, 10.0, 100.0], rtol=1e-15)
    assert parse_range("2.5", "x").tolist() == [2.5]
    for bad in ("1:2", "1:2:0", "0:1:3:log", "1:2:3:cubic"):
        with pytest.raises(ValueError, match="START:STOP:N"):
            parse_range(bad, "x")


def test_dask_address(tmp_path, capsys) -> None:
    distributed = pytest.importorskip("distributed")
    # in-process cluster on the inproc:// transport (no socket), one worker thread, no dashboard
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    try:
        out = tmp_path / "study.csv"
        assert main([*ARGS, "--dask", cluster.scheduler_address, "--out", str(out)]) == 0
    finally:
        cluster.close()
    assert "3 ok" in capsys.readouterr().err and len(out.read_text().splitlines()) == 4


def test_floquet_analysis(tmp_path, capsys) -> None:
    cracked = tmp_path / "cracked.toml"
    cracked.write_text(Path(PRESET).read_text() + '\n[crack]\nposition = 0.6\ndepth_ratio = 0.2\nmodel = "open"\n')
    args = ["sweep", str(cracked), "--analysis", "floquet", "--speed", "100", "--grid", "crack.depth_ratio=0.1:0.3:2",
            "--metric", "spectral_radius", "--metric", "stable", "--out", str(tmp_path / "f.nc")]  # fmt: skip
    assert main(args) == 0
    with xr.open_dataset(tmp_path / "f.nc", engine="scipy") as ds:
        assert np.all(ds["spectral_radius"].values < 1.0) and np.all(ds["stable"].values == 1.0)
