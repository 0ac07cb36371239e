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


def test_serve_runs_app_server_with_address_and_port_in_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    from rotorlab.cli import build_parser, serve_command

    monkeypatch.setenv("ROTORLAB_SESSION_BUDGET", "7")
    cmd, env, root = serve_command(build_parser().parse_args(["serve", "--address", "0.0.0.0", "--port", "8123"]))
    assert cmd[1:] == ["-m", "app.server"] and (root / "app" / "server.py").is_file()
    assert env["ROTORLAB_ADDRESS"] == "0.0.0.0" and env["ROTORLAB_PORT"] == "8123"
    assert env["ROTORLAB_SESSION_BUDGET"] == "7"  # the other variables pass through
    monkeypatch.delenv("ROTORLAB_PORT", raising=False)
    _, env, _ = serve_command(build_parser().parse_args(["serve"]))
    assert "ROTORLAB_PORT" not in env  # no option: app.server's default (or the caller's variable) applies


def test_serve_reports_a_bad_port_without_traceback() -> None:
    import subprocess
    import sys

    from rotorlab.cli import build_parser, serve_command

    cmd, env, root = serve_command(build_parser().parse_args(["serve"]))
    result = subprocess.run(
        [*cmd, "--check"], env={**env, "ROTORLAB_PORT": "99999"}, cwd=root, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 2 and "ROTORLAB_PORT must be an integer" in result.stderr
    assert "Traceback" not in result.stderr and cmd[0] == sys.executable
