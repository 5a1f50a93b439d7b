"""scripts/calibrate_mechanism.py: the calibrated config reproduces the Section 5.1 numbers
(--check), a config that does not is caught, the documented fit calibrates the plant to the paper
on any machine, the config's values are a fixed point of the fit, --starts reports each
seeded start's end point with its check, and --peak-scale-k weighs the peaks; the check also
judges each number by the claims report's tolerance."""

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


def test_peak_scale_weighs_only_the_peak_residuals(calib, base_config, published_cell):
    # --peak-scale-k K: a peak miss of K kelvin weighs as much as 1.5 % of a bus; the bus
    # residuals do not change with it
    node_values = []
    for name, where, _, _ in calib.FREE:
        node = base_config
        for k in where:
            node = node[k]
        node_values.append(float(node[name]))
    default = calib.residuals(base_config, published_cell, node_values)
    heavier = calib.residuals(base_config, published_cell, node_values, peak_scale_k=0.01)
    assert heavier[:3] == pytest.approx(3.0 * default[:3], rel=1e-12)
    assert list(heavier[3:]) == list(default[3:])


def test_check_judges_each_number_by_the_claims_report_tolerance_too(calib, base_config, published_cell, repo_root,
                                                                     tmp_path):
    from ventreserve.paper.claims import load_claims

    tolerances = {c.key: c.tolerance for c in load_claims(repo_root / "paper" / "claims.yaml").claims}
    rows = calib.check(base_config, published_cell)[:len(calib.CHECKS)]
    for r, (name, col, f, _, _) in zip(rows, calib.CHECKS):
        assert r["quantity"] == name
        tol = tolerances[f"mechanism.shared.f{round(f * 100):03d}.{col}"]
        assert r["claims_ok"] == tol.within(r["published"], r["rebuilt"])
        assert r["claims_tolerance"] == tol.describe().replace("±", "+-")
    assert {r["claims_tolerance"] for r in rows if r["quantity"].startswith("t_b_peak_c")} == {"+-0.02"}
    # the tolerances are read from claims.yaml, not written into the script: a wider one is picked up
    text = (repo_root / "paper" / "claims.yaml").read_text()
    text, n = re.subn(r"(  mech_t_b:\n    abs: )0\.02", r"\g<1>0.5", text)
    assert n == 1
    wide = tmp_path / "claims.yaml"
    wide.write_text(text)
    assert {tol.abs for (col, _), tol in calib.claims_tolerances(wide).items() if col == "t_b_peak_c"} == {0.5}
    # the check's verdict (and exit status) stays issue 2's: the claims column is information
    assert all(r["ok"] for r in rows)


def test_peak_scale_is_refused_where_it_means_nothing(calib):
    for argv in (["--peak-scale-k", "0"], ["--peak-scale-k", "0.01", "-0.01"], ["--check", "--peak-scale-k", "0.01"],
                 ["--starts", "2", "--peak-scale-k", "0.03", "0.01"], ["--check", "--recheck-cell", "x.json"],
                 ["--starts", "2", "--recheck-cell", "x.json"]):
        with pytest.raises(SystemExit) as err:
            calib.main(argv)
        assert err.value.code == 2


def test_fit_reports_its_weight_and_the_check_of_its_end_point(calib, base_config, published_cell, tmp_path):
    out = tmp_path / "fit.json"
    assert calib.main(["--peak-scale-k", "0.03", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["mode"] == "fit" and result["peak_scale_k"] == 0.03
    # the check is of the end point moved to the step grid, the values a person copies into config
    gridded = result["values_on_grid"]
    assert gridded == calib.on_step_grid(result["values"], base_config["plant"]["dt_s"])
    checked = calib.check(calib.with_values(base_config, list(gridded.values())), published_cell)
    assert result["check"] == json.loads(json.dumps(checked))
    assert result["meets_paper"] == all(r["ok"] for r in checked)
    assert result["claims_misses"] == [r["quantity"] for r in checked if r.get("claims_ok") is False]


def test_peak_scale_sweep_fits_once_per_weight_and_rechecks_with_the_other_cell(calib, base_config, published_cell,
                                                                                 repo_root, tmp_path):
    # a cell 2 % warmer-running (smaller heat capacity): the recheck is the same end point with it
    other = {**json.loads((repo_root / "config" / "cell_p42a_published.json").read_text())}
    other["c_j_per_k"] *= 0.98
    other["data_origin"] = "synthetic"  # as a cell fitted to an embedded sample is
    other_path = tmp_path / "cell.json"
    other_path.write_text(json.dumps(other))
    out = tmp_path / "sweep.json"
    assert calib.main(["--peak-scale-k", "0.03", "0.02", "--recheck-cell", str(other_path), "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["mode"] == "peak_scale_sweep" and [r["peak_scale_k"] for r in result["rows"]] == [0.03, 0.02]
    from ventreserve.plant.parameters import read_cell_params

    for row in result["rows"]:
        fitted = calib.with_values(base_config, list(row["values_on_grid"].values()))
        assert row["check"] == json.loads(json.dumps(calib.check(fitted, published_cell)))
        rechecked = calib.check(fitted, read_cell_params(other_path))
        assert row["recheck"] == json.loads(json.dumps(rechecked))
        assert row["recheck_claims_misses"] == [r["quantity"] for r in rechecked if r.get("claims_ok") is False]
        # another cell is another plant: the peaks move
        assert rechecked[0]["rebuilt"] != row["check"][0]["rebuilt"]
    # the figure of the trade, from the sweep's file; no fit
    from ventreserve.paper import style

    fig = calib.draw_trade({"config start": result})
    assert style.layout_problems(fig, placed_width_pt=style.TEXT_WIDTH_PT) == []
    ax = fig.axes[0]
    # one marker series per cell: the fit's (filled) and the recheck's (open), each point a fit
    series = [line for line in ax.get_lines() if line.get_linestyle() == "None"]
    assert [len(line.get_xdata()) for line in series] == [2, 2]
    assert series[0].get_ydata()[0] == pytest.approx(1e3 * (result["rows"][0]["check"][2]["rebuilt"] - 40.18))
    # a point from a cell fitted to an embedded sample puts the SYNTHETIC banner on the figure
    assert any("SYNTHETIC" in t["text"] for t in style.drawn_texts(fig))
    published_only = {**result, "rows": [{k: v for k, v in r.items() if k != "recheck"} for r in result["rows"]]}
    assert not any("SYNTHETIC" in t["text"] for t in style.drawn_texts(calib.draw_trade({"a": published_only})))
    pdf = tmp_path / "trade.pdf"
    assert calib.main(["--figure", str(pdf), "--from-json", f"a={out}"]) == 0
    assert pdf.stat().st_size > 0 and pdf.with_suffix(".png").stat().st_size > 0
    for argv in (["--figure", str(pdf)], ["--from-json", f"a={out}"], ["--figure", str(pdf), "--from-json", str(out)],
                 ["--figure", str(pdf), "--from-json", f"a={tmp_path / 'fit.json'}"]):
        with pytest.raises(SystemExit) as err:
            calib.main(argv)
        assert err.value.code == 2


def test_event_moves_to_the_step_grid_with_the_same_event_steps(calib):
    import numpy as np

    start, dur = "stress_case.event_start_s", "stress_case.event_duration_s"
    t = np.arange(0, 3000, 5.0)
    for s0, d0 in [(1220.59, 375.006), (1215.0, 375.0), (1212.5, 377.4), (1219.999999, 0.5)]:
        g = calib.on_step_grid({start: s0, dur: d0, "other": 1.5}, 5.0)
        assert g["other"] == 1.5 and g[start] % 5.0 == 0 and g[dur] % 5.0 == 0
        before = (t >= s0) & (t < s0 + d0)
        after = (t >= g[start]) & (t < g[start] + g[dur])
        assert (before == after).all(), (s0, d0, g)
