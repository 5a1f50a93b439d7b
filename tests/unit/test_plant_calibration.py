"""scripts/calibrate_mechanism.py: the calibrated config reproduces the Section 5.1 numbers
(--check), a config that does not is caught, and the documented fit reproduces the config."""

from __future__ import annotations

import json
import re

import pytest


@pytest.fixture(scope="module")
def calib(repo_script):
    return repo_script("scripts/calibrate_mechanism.py")


# The documented command (docs/plant.md "Calibration"): the fit started from the values of
# the calibration before the operative-temperature cabin loop.
DOCUMENTED_START = {
    "plant.cabin.solar_air_area_m2": 1.0, "stress_case.t_b0_c": 32.68, "plant.allocation.t_bat_set_c": 34.0,
    "stress_case.event_start_s": 1265.0, "stress_case.event_duration_s": 375.0, "stress_case.t_tr0_c": 24.0,
    "plant.cabin.solar_trim_area_m2": 0.6, "plant.cabin.h_trim_air_w_per_k": 40.0,
}


def test_check_passes_on_the_calibrated_config(calib, tmp_path):
    out = tmp_path / "check.json"
    assert calib.main(["--check", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["all_ok"] and len(result["rows"]) == len(calib.CHECKS) + 2
    assert all(r["ok"] for r in result["rows"])


def test_check_catches_a_config_that_misses_the_paper(calib, repo_root, tmp_path):
    text = (repo_root / "config" / "config.yaml").read_text()
    # a pack 0.5 K warmer at the start of the event: every peak moves ~0.5 K
    text, n = re.subn(r"^(  t_b0_c:\s*)([0-9.]+)", lambda m: f"{m.group(1)}{float(m.group(2)) + 0.5}", text,
                      count=1, flags=re.M)
    assert n == 1
    cfg = tmp_path / "config.yaml"
    cfg.write_text(text)
    out = tmp_path / "check.json"
    assert calib.main(["--check", "--config", str(cfg), "--json", str(out)]) == 1
    missed = {r["quantity"] for r in json.loads(out.read_text())["rows"] if not r["ok"]}
    assert {"t_b_peak_c f=0.30", "t_b_peak_c f=0.43", "t_b_peak_c f=0.80"} <= missed


def test_documented_fit_reproduces_the_config_values(calib, base_config, published_cell):
    values, numbers, _ = calib.fit(base_config, published_cell, DOCUMENTED_START)
    node = lambda key: (lambda parts: base_config[parts[0]][parts[1]][parts[2]] if len(parts) == 3  # noqa: E731
                        else base_config[parts[0]][parts[1]])(key.split("."))
    # config holds the fit rounded: 2 decimals (areas, temperatures), 1 W/K, and the event on the 5 s grid
    for key, fitted in values.items():
        tol = {"stress_case.event_start_s": 2.5, "stress_case.event_duration_s": 2.5,
               "plant.cabin.h_trim_air_w_per_k": 0.5}.get(key, 0.07)
        assert node(key) == pytest.approx(fitted, abs=tol), key
    assert numbers["t_b_peak_c"] == pytest.approx([39.96, 40.02, 40.18], abs=0.10)
