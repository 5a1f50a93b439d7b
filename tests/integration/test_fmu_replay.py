"""The compiled FMU: validation, analytic solutions, agreement with the Python plant, config
propagation and the replay stage. The FMU is compiled once per session (gcc, < 1 s)."""

from __future__ import annotations

import copy
import json
import zipfile
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from fmu_helpers import REPO_ROOT, build_into, cell_for, load_raw_config, make_run, plant_for, t_op_set_for

from ventreserve import ledger
from ventreserve.crosscheck.fmu import MODEL_IDENTIFIER, build, replay
from ventreserve.crosscheck.fmu.variables import build_variables
from ventreserve.plant import battery, bus, cabin, scenario


@pytest.fixture(scope="session")
def fmu_cfg():
    return load_raw_config()


@pytest.fixture(scope="session")
def fmu_path(fmu_cfg, tmp_path_factory):
    return build_into(fmu_cfg, tmp_path_factory.mktemp("fmu"))


@pytest.fixture(scope="session")
def plant(fmu_cfg):
    return plant_for(fmu_cfg)


X0 = {"t_a_c": 30.0, "t_tr_c": 35.0, "co2_ppm": 600.0, "t_b_c": 35.0}


def test_fmu_is_valid_and_complete(fmu_path, fmu_cfg):
    assert validate_fmu(str(fmu_path)) == []
    with zipfile.ZipFile(fmu_path) as zf:
        names = set(zf.namelist())
    assert {"modelDescription.xml", f"binaries/linux64/{MODEL_IDENTIFIER}.so", "sources/ventplant.c",
            "sources/ventplant_model.h"} <= names
    md = read_model_description(str(fmu_path))
    table = build_variables(fmu_cfg["plant"], cell_for(fmu_cfg), fmu_cfg["stress_case"], fmu_cfg["fmu"],
                            t_op_set_c=t_op_set_for(fmu_cfg))
    assert len(md.modelVariables) == len(table)
    assert {v.name for v in md.modelVariables if v.causality == "input"} == {
        "u_c", "fresh_fraction", "battery_share", "t_amb_c", "g_sol_w_per_m2", "power_w"}
    assert {"t_a_c", "t_tr_c", "co2_ppm", "t_b_c", "t_op_c", "q_bus_w", "q_cab_w", "q_bat_w", "q_unused_w"} <= {
        v.name for v in md.modelVariables if v.causality == "output"}


def test_pack_derivation_in_c_matches_python(fmu_path, plant):
    names = ["pack.heat_capacity_j_per_k", "pack.ha_w_per_k", "pack.r0_ohm", "pack.voltage_v"]
    res = simulate_fmu(str(fmu_path), stop_time=plant.dt_s, output_interval=plant.dt_s, output=names)
    p = plant.pack
    expected = [p.heat_capacity_j_per_k, p.ha_w_per_k, p.r0_ohm, p.voltage_v]
    np.testing.assert_allclose([res[n][-1] for n in names], expected, rtol=1e-14)


def test_battery_node_with_constant_heat_and_cooling_is_analytic(fmu_path, plant):
    # Constant R0 (no temperature coefficient), no cabin request (fixed air set-point far above
    # the cabin), a saturated battery request: the battery gets the whole bus, a constant cooling.
    dt, n, u_c, power_w, t_amb = plant.dt_s, 720, 0.5, 60000.0, 40.0
    overrides = {"battery.r0_temp_coeff_per_k": 0.0, "allocation.operative_target": 0, "allocation.t_cab_set_c": 200.0,
                 "allocation.k_bat_w_per_k": 1.0e7, "allocation.t_bat_set_c": 0.0}
    run = make_run(n, dt, X0, u_c=u_c, fresh_fraction=0.3, t_amb_c=t_amb, g_sol_w_per_m2=800.0, power_w=power_w)
    out = replay.simulate_run_fmu(fmu_path, run, dt, start_values=overrides)
    p = plant.pack
    q_bat = 3.4 * u_c * 1000.0  # COP(40 C) * u_c * P_max(40 C) of the config maps
    assert np.interp(40.0, plant.maps.t_amb_c, plant.maps.cop) * np.interp(40.0, plant.maps.t_amb_c,
                                                                             plant.maps.p_max_w) == 3400.0
    q_gen = battery.heat_generation_w(power_w / p.voltage_v, p.r0_ohm)
    np.testing.assert_allclose(out["q_bat_w"], q_bat, rtol=1e-12)
    np.testing.assert_allclose(out["q_gen_w"], q_gen, rtol=1e-12)
    k = np.arange(n + 1)
    t_inf = t_amb + (q_gen - q_bat) / p.ha_w_per_k
    euler_exact = t_inf + (X0["t_b_c"] - t_inf) * (1.0 - dt * p.ha_w_per_k / p.heat_capacity_j_per_k) ** k
    np.testing.assert_allclose(out["t_b_c"], euler_exact, rtol=0, atol=1e-9)
    continuous = battery.constant_input_solution_c(X0["t_b_c"], k * dt, q_gen, q_bat, p.ha_w_per_k, t_amb,
                                                   p.heat_capacity_j_per_k)
    # Explicit Euler at dt << C/hA (~2.5e4 s): within 1 mK of the exact exponential over an hour.
    assert np.max(np.abs(out["t_b_c"] - continuous)) < 1e-3
    assert out["t_b_c"][-1] - X0["t_b_c"] > 1.0  # the case actually moves the pack


def test_co2_reaches_its_steady_state(fmu_path, plant):
    dt, n, f = plant.dt_s, 360, 0.43
    run = make_run(n, dt, X0, u_c=1.0, fresh_fraction=f, t_amb_c=40.0, g_sol_w_per_m2=800.0, power_w=20000.0)
    out = replay.simulate_run_fmu(fmu_path, run, dt)
    c = plant.cabin
    c_ss = cabin.co2_steady_state_ppm(c, f)
    rate = f * c.fresh_air_max_m3_per_s / c.volume_m3
    k = np.arange(n + 1)
    np.testing.assert_allclose(out["co2_ppm"], c_ss + (X0["co2_ppm"] - c_ss) * (1 - dt * rate) ** k, atol=1e-9)
    assert out["co2_ppm"][-1] == pytest.approx(c_ss, abs=1e-3)
    assert c_ss == pytest.approx(420.0 + 240.0 / f, rel=1e-9)  # the paper's C_out + K / f


@pytest.mark.parametrize("target", ["operative", "fixed_air"])
@pytest.mark.parametrize("mode", [bus.SHARED, bus.DECOUPLED])
def test_fmu_matches_python_plant_on_a_short_run(fmu_cfg, fmu_path, mode, target):
    # The same FMU in both cabin-loop targets: its default (the paper's plant, operative
    # temperature) and, with allocation.operative_target = 0, the fixed air set-point.
    plant = plant_for(fmu_cfg, operative=target == "operative")
    rng = np.random.default_rng(6)
    n, dt = 150, plant.dt_s
    run = make_run(n, dt, X0,
                   u_c=rng.uniform(0.0, 1.0, n), fresh_fraction=rng.uniform(0.1, 1.0, n),
                   battery_share=rng.uniform(0.0, 0.6, n), t_amb_c=np.linspace(18.0, 52.0, n),
                   g_sol_w_per_m2=rng.uniform(0.0, 1000.0, n), power_w=rng.uniform(0.0, 150000.0, n))
    starts = {"allocation.mode": 1} if mode == bus.DECOUPLED else {}
    if target == "fixed_air":
        starts["allocation.operative_target"] = 0
    fmu = replay.simulate_run_fmu(fmu_path, run, dt, start_values=starts)
    py = replay.simulate_run_python(plant, run, mode=mode)
    diffs = replay.max_abs_differences(fmu, py)
    for k in ("t_a_c", "t_tr_c", "co2_ppm", "t_b_c", "t_op_c"):
        assert diffs[k] < 1e-9, (k, diffs[k])
    for k in replay.COMPARED_FLOWS:
        assert diffs[k] < 1e-7, (k, diffs[k])
    assert np.ptp(py["t_b_c"]) > 0.1 and np.ptp(py["q_bat_w"]) > 100.0  # a run that exercises the plant
    np.testing.assert_allclose(fmu["e_comp_kwh"][-1], np.sum(py["p_comp_w"]) * dt / 3.6e6, rtol=1e-12)


def _air_target_runs(plant, n=480):
    # The compensated air set-point over its whole range: from a cold trim under a cold, dark
    # ambient warming up (held at t_cab_air_max_c, then free), and from a sun-soaked trim
    # (held at t_cab_air_min_c).
    cold = make_run(n, plant.dt_s, {"t_a_c": 10.0, "t_tr_c": 2.0, "co2_ppm": 500.0, "t_b_c": 25.0}, u_c=0.7,
                    fresh_fraction=0.5, t_amb_c=np.linspace(-5.0, 55.0, n), g_sol_w_per_m2=np.linspace(0.0, 1000.0, n),
                    power_w=30000.0)
    hot = make_run(n, plant.dt_s, {"t_a_c": 45.0, "t_tr_c": 55.0, "co2_ppm": 420.0, "t_b_c": 32.0}, u_c=1.0,
                   fresh_fraction=0.43, t_amb_c=45.0, g_sol_w_per_m2=1000.0, power_w=20000.0)
    return cold, hot


def test_compensated_air_target_matches_python_over_its_whole_range(fmu_path, plant):
    a, c = plant.allocation, plant.cabin
    targets = []
    for run in _air_target_runs(plant):
        out = replay.simulate_run_fmu(fmu_path, run, plant.dt_s)
        res = simulate_fmu(str(fmu_path), stop_time=len(run) * plant.dt_s, output_interval=plant.dt_s,
                           input=replay.input_signals(run, plant.dt_s), output=["t_cab_air_target_c"],
                           start_values={f"initial.{k}": float(run[k].iloc[0])
                                         for k in ("t_a_c", "t_tr_c", "co2_ppm", "t_b_c")})
        fmu_target = np.asarray(res["t_cab_air_target_c"][1:])  # the set-point of the step ending at k + 1
        py = replay.simulate_run_python(plant, run)
        py_target = cabin.air_target_c(py["t_tr_c"][:-1], a.t_op_set_c, c.operative_air_weight, a.t_cab_air_min_c,
                                       a.t_cab_air_max_c)
        np.testing.assert_allclose(fmu_target, py_target, rtol=0, atol=1e-12)
        diffs = replay.max_abs_differences(out, py)
        for k in ("t_a_c", "t_tr_c", "t_b_c", "t_op_c"):
            assert diffs[k] < 1e-9, (k, diffs[k])
        assert diffs["q_cab_w"] < 1e-7
        targets.append(fmu_target)
    targets = np.concatenate(targets)
    assert np.any(targets == a.t_cab_air_max_c) and np.any(targets == a.t_cab_air_min_c)
    assert np.any((targets > a.t_cab_air_min_c) & (targets < a.t_cab_air_max_c))


def test_the_operative_target_holds_operative_temperature_under_maximum_cooling(fmu_path, plant):
    # The paper's stress case (40 C, 800 W/m2) at full compressor for 2 h: with the compensated
    # set-point the cabin loop brings T_op to the set-point; holding the air at t_cab_set_c
    # instead leaves the sun-loaded trim carrying T_op well above it.
    dt, n = plant.dt_s, int(7200 / plant.dt_s)
    x0 = {"t_a_c": 40.0, "t_tr_c": 45.0, "co2_ppm": 420.0, "t_b_c": 30.0}
    run = make_run(n, dt, x0, u_c=1.0, fresh_fraction=0.43, t_amb_c=40.0, g_sol_w_per_m2=800.0, power_w=20000.0)
    held = replay.simulate_run_fmu(fmu_path, run, dt)
    fixed = replay.simulate_run_fmu(fmu_path, run, dt, start_values={"allocation.operative_target": 0})
    t_set = plant.allocation.t_op_set_c
    last_half_hour = slice(-int(1800 / dt), None)
    assert np.max(np.abs(held["t_op_c"][last_half_hour] - t_set)) < 0.25
    assert np.min(fixed["t_op_c"][last_half_hour]) > t_set + 1.0


def test_invalid_cabin_target_parameters_stop_initialization(fmu_path, plant):
    from fmpy.fmi1 import FMICallException

    for bad in ({"allocation.operative_target": 2},
                {"allocation.t_cab_air_min_c": 30.0, "allocation.t_cab_air_max_c": 20.0}):
        with pytest.raises(FMICallException, match="fmi2ExitInitializationMode failed"):
            simulate_fmu(str(fmu_path), stop_time=plant.dt_s, output_interval=plant.dt_s, start_values=bad)


def test_a_config_change_moves_fmu_and_python_plant_together(fmu_cfg, fmu_path, tmp_path):
    changed = copy.deepcopy(fmu_cfg)
    changed["plant"]["cabin"]["ua_w_per_k"] *= 2.0
    changed["plant"]["maps"]["cop"] = [0.8 * v for v in changed["plant"]["maps"]["cop"]]
    changed["plant"]["battery"]["exposed_ha_fraction"] *= 3.0
    new_fmu = build_into(changed, tmp_path)
    md = read_model_description(str(new_fmu))
    start = {v.name: v.start for v in md.modelVariables}
    assert float(start["cabin.ua_w_per_k"]) == changed["plant"]["cabin"]["ua_w_per_k"]
    assert float(start["maps.cop[5]"]) == changed["plant"]["maps"]["cop"][4]

    plant_base, plant_new = plant_for(fmu_cfg), plant_for(changed)
    case = scenario.StressCase.from_config(fmu_cfg["stress_case"])
    run = replay.record_scenario_run(plant_base, case, 0.43).iloc[:200].reset_index(drop=True)
    run["u_c"] = 0.45  # a capacity-limited cabin, so that the envelope and COP changes show in T_a
    fmu_base = replay.simulate_run_fmu(fmu_path, run, plant_base.dt_s)
    fmu_new = replay.simulate_run_fmu(new_fmu, run, plant_new.dt_s)
    py_new = replay.simulate_run_python(plant_new, run)
    py_base = replay.simulate_run_python(plant_base, run)
    for k in ("t_a_c", "t_b_c", "t_op_c"):
        assert np.max(np.abs(fmu_new[k] - fmu_base[k])) > 0.05, k       # the change matters ...
        assert np.max(np.abs(fmu_new[k] - py_new[k])) < 1e-9, k          # ... equally in both engines
        assert np.max(np.abs(py_new[k] - py_base[k])) > 0.05, k


def test_fmu_steps_in_multiples_of_dt_only(fmu_path, plant):
    from fmpy.fmi1 import FMICallException

    with pytest.raises(FMICallException, match="fmi2DoStep failed"):
        simulate_fmu(str(fmu_path), stop_time=10 * plant.dt_s, output_interval=0.7 * plant.dt_s)
    # A communication step of two plant steps is two Euler steps with the inputs held.
    coarse = simulate_fmu(str(fmu_path), stop_time=10 * plant.dt_s, output_interval=2 * plant.dt_s, output=["t_b_c"])
    fine = simulate_fmu(str(fmu_path), stop_time=10 * plant.dt_s, output_interval=plant.dt_s, output=["t_b_c"])
    np.testing.assert_array_equal(coarse["t_b_c"], fine["t_b_c"][::2])


def test_fmu_refuses_a_foreign_guid(fmu_path, tmp_path):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu_path))
    unzipdir = extract(str(fmu_path), str(tmp_path / "x"))
    slave = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="wrong_guid")
    with pytest.raises(Exception, match="instantiate|Failed"):
        slave.instantiate()
    slave.freeLibrary()


def test_replay_stage_end_to_end(fmu_cfg, fmu_path, plant, tmp_path):
    case = scenario.StressCase.from_config(fmu_cfg["stress_case"])
    run_path = tmp_path / "runs" / "proposed.parquet"
    ledger.write_table_parquet(run_path, replay.record_scenario_run(plant, case, 0.43), "synthetic")
    report = tmp_path / "build.json"
    ledger.write_json(report, {"compiler": build.gcc_version(), "variables_by_causality": {}})
    params = {"plant": fmu_cfg["plant"], "fmu": fmu_cfg["fmu"],
              "comfort": {"t_op_set_c": fmu_cfg["control"]["setpoints"]["t_op_set_c"],
                          "settling_s": fmu_cfg["control"]["gates"]["settling_s"]}}
    cell_file = str(REPO_ROOT / "config" / "cell_p42a_published.json")
    out = SimpleNamespace(json=tmp_path / "fmi.json", trajectories=tmp_path / "replay.parquet",
                          numbers=tmp_path / "fmu.json")
    replay.run_stage(params, SimpleNamespace(fmu=str(fmu_path), run=str(run_path), cell=cell_file,
                                             build_report=str(report)), out, str(tmp_path / "replay.log"))
    summary = json.loads(out.json.read_text())
    for key in ("n_variables", "max_abs_diff_t_b_c", "max_abs_diff_co2_ppm", "max_abs_diff_t_op_c", "t_b_peak_c",
                "co2_peak_ppm", "t_op_rmse_c"):
        assert key in summary
    assert summary["n_variables"] == len(read_model_description(str(fmu_path)).modelVariables)
    assert max(summary["max_abs_diff_t_b_c"], summary["max_abs_diff_co2_ppm"], summary["max_abs_diff_t_op_c"]) < 1e-9
    for k in ("t_b_peak_c", "co2_peak_ppm", "t_op_rmse_c"):
        assert summary[k] == pytest.approx(summary["python"][k], abs=1e-9)
    # The Python replay holds the FMU's cabin target, so the run recorded on the paper's plant
    # is reproduced (not only FMU vs Python).
    assert summary["cabin_target"] == "operative" and summary["fmu_t_op_set_c"] == plant.allocation.t_op_set_c
    assert max(summary["recorded_vs_python_max_abs_diff"].values()) < 1e-9
    # The compliant-floor stress case: CO2 approaches C_out + K / f from below, the pack nears 40 C.
    assert 900.0 < summary["co2_peak_ppm"] < cabin.co2_steady_state_ppm(plant.cabin, 0.43) + 1e-6
    assert summary["t_b_peak_c"] > case.t_b0_c
    records = {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}
    assert {"fmu.n_variables", "fmu.t_b_peak_c", "fmu.co2_peak_ppm", "fmu.t_op_rmse_c", "fmu.max_abs_diff_t_b_c",
            "fmu.max_abs_diff_co2_ppm", "fmu.max_abs_diff_t_op_c"} <= set(records)
    assert records["fmu.t_b_peak_c"]["unit"] == "degC" and records["fmu.co2_peak_ppm"]["unit"] == "ppm"
    assert records["fmu.t_b_peak_c"]["data_origin"] == "synthetic"  # inherited from the run's metadata
    traj = pd.read_parquet(out.trajectories)
    assert len(traj) == summary["n_steps"] + 1 and "fmu_t_b_c" in traj and "python_t_b_c" in traj


def test_replay_follows_a_fixed_air_fmu(fmu_cfg, tmp_path):
    # An FMU built without an operative target is replayed against the fixed-air Python plant.
    fixed_fmu = build_into(fmu_cfg, tmp_path, operative=False)
    fixed_plant = plant_for(fmu_cfg, operative=False)
    run = replay.record_scenario_run(fixed_plant, scenario.StressCase.from_config(fmu_cfg["stress_case"]), 0.43)
    run_path = tmp_path / "run.parquet"
    ledger.write_table_parquet(run_path, run.iloc[:240].reset_index(drop=True), "model")
    comfort = {"t_op_set_c": t_op_set_for(fmu_cfg), "settling_s": 0.0}
    summary, _ = replay.replay(fixed_fmu, run_path, fmu_cfg["plant"], cell_for(fmu_cfg), fmu_cfg["fmu"], comfort)
    assert summary["cabin_target"] == "fixed_air" and summary["fmu_t_op_set_c"] is None
    assert max(summary["max_abs_diff"][k] for k in ("t_b_c", "co2_ppm", "t_op_c")) < 1e-9
    assert max(summary["recorded_vs_python_max_abs_diff"].values()) < 1e-9


def test_bad_recorded_runs_are_rejected_with_the_reason(plant, tmp_path):
    with pytest.raises(FileNotFoundError, match="control stage"):
        replay.read_recorded_run(tmp_path / "missing.parquet", plant.dt_s)
    run = make_run(10, plant.dt_s, X0, u_c=1.0)
    run.drop(columns=["power_w"]).to_parquet(tmp_path / "a.parquet")
    with pytest.raises(replay.ReplayError, match="power_w"):
        replay.read_recorded_run(tmp_path / "a.parquet", plant.dt_s)
    run.assign(time_s=run.time_s * 2).to_parquet(tmp_path / "b.parquet")
    with pytest.raises(replay.ReplayError, match="plant.dt_s"):
        replay.read_recorded_run(tmp_path / "b.parquet", plant.dt_s)
    run.assign(u_c=np.nan).to_parquet(tmp_path / "c.parquet")
    with pytest.raises(replay.ReplayError, match="u_c"):
        replay.read_recorded_run(tmp_path / "c.parquet", plant.dt_s)


def test_control_stage_run_format_with_a_final_state_row(fmu_cfg, plant, tmp_path):
    # The control stage appends the final state as a last row with NaN actions, and extra columns.
    case = scenario.StressCase.from_config(fmu_cfg["stress_case"])
    run = replay.record_scenario_run(plant, case, 0.6).iloc[:50].reset_index(drop=True)
    py = replay.simulate_run_python(plant, run)
    final = {"time_s": 50 * plant.dt_s, **{k: np.nan for k in ("u_c", "fresh_fraction", "battery_share", "t_amb_c",
                                                                "g_sol_w_per_m2", "power_w")},
             **{k: py[k][50] for k in ("t_a_c", "t_tr_c", "co2_ppm", "t_b_c", "t_op_c")}}
    recorded = pd.concat([run, pd.DataFrame([final])], ignore_index=True).assign(cbf_status="admissible")
    recorded.to_parquet(tmp_path / "run.parquet")
    back = replay.read_recorded_run(tmp_path / "run.parquet", plant.dt_s)
    assert len(back) == 50 and back.attrs["final_state"]["t_b_c"] == py["t_b_c"][50]
    assert max(replay.recorded_differences(back, replay.simulate_run_python(plant, back)).values()) < 1e-12
    recorded.loc[50, "t_b_c"] += 0.5  # a final state the plant does not reproduce is reported
    recorded.to_parquet(tmp_path / "run2.parquet")
    back2 = replay.read_recorded_run(tmp_path / "run2.parquet", plant.dt_s)
    assert replay.recorded_differences(back2, replay.simulate_run_python(plant, back2))["t_b_c"] == pytest.approx(0.5)
