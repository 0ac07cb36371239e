"""The ``rotorlab`` console script: CSV output, units, and errors as messages rather than tracebacks."""

import csv
import io

import pytest

from rotorlab.cli import main


def _rows(text: str) -> list[list[str]]:
    return list(csv.reader(io.StringIO(text)))


def test_eigen_writes_one_row_per_speed(capsys):
    out = io.StringIO()
    assert main(["delaval", "eigen", "--crack-depth", "0.5", "--points", "31"], out=out) == 0
    rows = _rows(out.getvalue())
    assert rows[0][0] == "speed_rad_s" and len(rows) == 32 and len(rows[1]) == 13
    assert "unstable bands" in capsys.readouterr().err


def test_rpm_flag_converts_to_rad_per_s():
    out = io.StringIO()
    main(["delaval", "forced", "--rpm", "--speed-min", "60", "--speed-max", "120", "--points", "2"], out=out)
    speeds = [float(r[0]) for r in _rows(out.getvalue())[1:]]
    assert speeds == pytest.approx([6.283185307179586, 12.566370614359172], rel=1e-12)


def test_time_response_columns():
    out = io.StringIO()
    main(["delaval", "time", "--gravity", "--samples", "11", "--duration", "0.1"], out=out)
    rows = _rows(out.getvalue())
    assert rows[0] == ["t_s", "x_m", "y_m", "z_m"] and len(rows) == 12


def test_invalid_depth_is_a_message_not_a_traceback(capsys):
    assert main(["delaval", "eigen", "--crack-depth", "0.75"], out=io.StringIO()) == 2
    err = capsys.readouterr().err
    assert "crack_depth" in err and "Traceback" not in err
