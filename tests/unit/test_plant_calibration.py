"""scripts/calibrate_mechanism.py: the calibrated config reproduces the Section 5.1 numbers
(--check), a config that does not is caught, the documented fit calibrates the plant to the paper
on any machine, the config's values are a fixed point of the fit, and --starts reports each
seeded start's end point with its check."""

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


def test_documented_fit_calibrates_the_plant_to_the_paper(calib, base_config, published_cell):
    # The fit from the documented start reaches every Section 5.1 number within its tolerance.
    # Where it ends depends on the CPU's floating-point details (docs/plant.md, "Calibration"):
    # the config's values are where it ended on the machine that made them, so they are not
    # compared here; that they are a calibration is the next test and the --check test above.
    values, numbers, _ = calib.fit(base_config, published_cell, DOCUMENTED_START)
    assert numbers["t_b_peak_c"] == pytest.approx([39.96, 40.02, 40.18], abs=0.10)
    fitted = calib.with_values(base_config, list(values.values()))
    missed = [r["quantity"] for r in calib.check(fitted, published_cell) if not r["ok"]]
    assert not missed


def test_config_values_are_a_fixed_point_of_the_fit(calib, base_config, published_cell):
    # Started from the config's own (rounded) values, the fit stays there: they are a local
    # solution of the calibration, not values that a fit would move away from.
    values, _, res = calib.fit(base_config, published_cell)
    for key, fitted in values.items():
        group, *path = key.split(".")
        node = base_config[group]
        for k in path:
            node = node[k]
        assert fitted == pytest.approx(node, rel=1e-6), key
    assert res.status > 0


def test_starts_fill_the_bounds_one_per_stratum_and_repeat_with_their_seed(calib):
    rows = calib.starts(5, seed=3)
    assert rows == calib.starts(5, seed=3) and rows != calib.starts(5, seed=4)
    for name, where, lo, hi in calib.FREE:
        v = sorted(r[f"{'.'.join(where)}.{name}"] for r in rows)
        # a Latin hypercube: one start in each fifth of every value's range
        assert [int((x - lo) / (hi - lo) * 5) for x in v] == [0, 1, 2, 3, 4], name


def test_multi_start_reports_each_end_point_with_its_check(calib, base_config, published_cell, tmp_path, capsys):
    out = tmp_path / "multi.json"
    assert calib.main(["--starts", "1", "--starts-seed", "2", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    (row,) = result["rows"]
    assert result["mode"] == "multi_start" and row["start"] == calib.starts(1, seed=2)[0]
    # the reported verdict is the check of the reported end point
    checked = calib.check(calib.with_values(base_config, list(row["values"].values())), published_cell)
    assert row["meets_paper"] == all(r["ok"] for r in checked)
    assert row["missed"] == [r["quantity"] for r in checked if not r["ok"]]
    assert result["n_meet_paper"] == int(row["meets_paper"])
    assert "end points meet every Section 5.1 tolerance" in capsys.readouterr().out
    for argv in (["--starts", "0"], ["--starts", "2", "--check"],
                 ["--starts", "2", "--start", "stress_case.t_b0_c=30"]):
        with pytest.raises(SystemExit) as err:
            calib.main(argv)
        assert err.value.code == 2
