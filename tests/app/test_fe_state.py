"""The FE page's state without a browser: apply() sets both forms, figure presets apply in one click with their
caption, a rotor-file upload drives the views (a bad one names the key), exports hold the plotted data, and the
URL fields are validated by the form's bounds."""

import asyncio
import io
import json
import threading
import tomllib
import zipfile

import numpy as np
import pytest
from app.common import apply_query, csv_payload, to_toml
from app.fe import compute
from app.fe.forms import PRESET_DIR, preset_label, upload_entry, with_upload
from app.fe.page import FIELDS, URL_PREFIX, FERotorPage, _mirror, accept_upload
from app.fe.presets import figure_presets
from app.units import rad_s_to_rpm

from app import limits
from rotorlab.io import RotorFileError, load_rotor

GOOD = (PRESET_DIR / "two_disk_rotor.toml").read_bytes()


def test_apply_sets_live_and_settled_forms_and_rejects_unknown_fields() -> None:
    page = FERotorPage()
    page.apply({"crack_depth": 0.3, "log_support_stiffness": 5.5, "drive": "ramp", "output_position": 0.25})
    for form in (page.form, page.settled):
        assert form.crack_depth == 0.3 and form.settings.support_stiffness == pytest.approx(10**5.5)
    assert page.runup.settings == page.settled.settings and page.runup.run.node == 3
    with pytest.raises(ValueError, match="unknown FE field"):
        page.apply({"crack_dpeth": 0.3})
    with pytest.raises(ValueError, match="crack_depth"):
        page.apply({"crack_depth": 0.9})  # outside the slider's bounds
    assert page.form.crack_depth == 0.3  # unchanged


def test_preset_then_overrides() -> None:
    page = FERotorPage()
    page.apply({"preset": "two_disk_rotor", "support_damping": 77.0})
    assert page.form.preset == "two_disk_rotor" and page.settled.support_damping == 77.0
    assert page.form.log_support_stiffness == pytest.approx(6.0)  # the file's 1e6 N/m, reset by the preset


@pytest.mark.parametrize("key", sorted(figure_presets()))
def test_figure_presets_apply_with_their_caption(key: str) -> None:
    page = FERotorPage()
    figure = figure_presets()[key]
    page.figure.value = key
    assert figure.title in page.caption.object and len(figure.caption) > 100
    for name, value in figure.form.items():
        assert getattr(page.settled, name) == pytest.approx(value) if isinstance(value, float) else value, name
    assert page.runup.run.result.success


def test_captured_preset_shows_the_sommerfeld_capture() -> None:
    page = FERotorPage()
    page.figure.value = "paper001_fig5_stiffness_captured"
    assert page.runup.critical is not None
    assert page.runup.run.result.speed.max() < 1.05 * page.runup.critical  # stays below the critical speed


def test_good_upload_becomes_the_rotor_and_bad_ones_name_the_key() -> None:
    page = FERotorPage()
    page.upload.filename, page.upload.value = "mine.toml", GOOD
    assert not page.upload_alert.visible, page.upload_alert.object
    assert page.form.preset.startswith("upload_") and page.settled.preset == page.form.preset
    assert page.runup.run.result.node_positions[-1] == pytest.approx(load_rotor(GOOD).node_positions[-1])
    bad = GOOD.replace(b"density", b"densty", 1)
    page.upload.filename, page.upload.value = "bad.toml", bad
    assert page.upload_alert.visible and "densty" in page.upload_alert.object
    assert "Traceback" not in page.upload_alert.object
    with pytest.raises(RotorFileError, match="TOML"):
        accept_upload("x.toml", b"[shaft\nlength = 1")
    with pytest.raises(ValueError, match="at most 65,536"):
        accept_upload("big.toml", b"#" * 70_000)


def test_an_upload_reaches_the_live_process_with_its_job() -> None:
    # The uploads are kept per process (app.fe.forms._UPLOADS) and the live views compute in the live process,
    # a spawned interpreter that has never seen the upload: the job carries it (with_upload).
    page = FERotorPage()
    page.upload.filename, page.upload.value = "mine.toml", GOOD
    key = page.form.preset
    entry = upload_entry(key)
    assert entry is not None and entry[:2] == (key, "mine.toml") and upload_entry("two_disk_rotor") is None
    got: list[str] = []

    def run() -> None:  # an event loop of its own, as the server's (pytest may have one running)
        job = limits.run_within_budget(with_upload, entry, preset_label, key, live=True, budget=120.0)
        got.append(asyncio.run(job))

    thread = threading.Thread(target=run)
    thread.start()
    thread.join()
    assert got == ["uploaded file mine.toml"]


def test_exports_hold_the_plotted_data() -> None:
    page = FERotorPage()
    tables = page.campbell_tables()
    cr = compute.campbell(page.form.settings)
    np.testing.assert_allclose(tables["frequencies"]["speed [rpm]"], rad_s_to_rpm(cr.speeds))
    content, name = csv_payload("fe_campbell", tables)
    assert name == "fe_campbell_csv.zip" and len(zipfile.ZipFile(io.BytesIO(content)).namelist()) == 2
    ub = page.unbalance_tables()["unbalance_response"]
    assert np.max(ub["|X| [mm]"]) == pytest.approx(
        1e3 * np.abs(compute.unbalance_response(page.form.settings).x[:, 6]).max()
    )
    run = page.runup_tables()
    assert run["time_series"]["time [s]"].size == page.runup.run.result.t.size
    rotor_file = tomllib.loads(to_toml(page.parameters()))
    assert rotor_file["meta"]["form"]["preset"] == "paper001_fe_rotor"
    assert load_rotor({k: v for k, v in rotor_file.items() if k != "meta"}).n_nodes == 13
    json.dumps(page.parameters())


def test_url_fields_are_prefixed_and_validated() -> None:
    page = FERotorPage()
    state = _mirror(page.settled, page.form)  # as the page links them
    problems = apply_query(state, [URL_PREFIX + n for n in FIELDS],
                           {"fe_crack_depth": "0.25", "fe_support_damping": "9999", "fe_drive": "torque"})  # fmt: skip
    assert page.form.crack_depth == 0.25 and page.form.drive == "torque"
    assert page.settled.crack_depth == 0.25 and page.settled.drive == "torque"  # both forms take the link's values
    page.form.crack_depth = 0.3  # a drag's step: the link does not follow...
    assert state.fe_crack_depth == 0.25
    page.settled.crack_depth = 0.3  # ...its release does
    assert state.fe_crack_depth == 0.3
    assert len(problems) == 1 and "fe_support_damping" in problems[0]
    assert page.form.support_damping == 20.0
    assert all(n.startswith(URL_PREFIX) for n in state.param if n != "name")
