"""P42A electrothermal identification at 40 °C (paper Section 2.1, Table 2, Fig. 4).

Model (paper Eq. 5 at cell scale, no active cooling)::

    C dT/dt = I^2 R0 - hA (T - T_amb)

integrated exactly under a zero-order hold of the logged current (between two records the
current is the earlier record's), so irregular Arbin logging needs no resampling. The heat
input of an interval is its time-mean I^2, which is what thinning preserves.

Identifiability. Temperature alone fixes only the ratios R0/C and hA/C: scaling C, hA and R0
by one factor gives the same T(t). R0 is therefore fitted jointly from the terminal-voltage
steps at current transitions (dV = R0 dI across records at most ``edge_max_dt_s`` apart,
i.e. the instantaneous ohmic resistance of pulse tests), and the two residual groups are
weighted by their own noise levels (two-pass: fit, estimate each group's residual sd, refit).
The chamber temperature T_amb and the initial cell temperature of each test are nuisance
parameters fitted with C, hA and R0 (a chamber a few tenths of a kelvin off its set point
would otherwise bias hA). Intervals come from the Jacobian at the optimum
(cov = s^2 (J^T J)^-1) with Student-t quantiles; they assume white residuals, so on real
data with model error they are lower bounds on the uncertainty.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import optimize, stats

from .. import ledger
from ..logs import stage_logger
from . import raw

STAGE = "battery"


# ----------------------------------------------------------------------------- physics


def simulate_temperature_c(t_s, i2_a2, c_j_per_k, ha_w_per_k, r0_ohm, t_amb_c, t0_c):
    """Cell temperature [C] at the record times ``t_s`` [s].

    Parameters
    ----------
    t_s : (n,) record times [s], non-decreasing
    i2_a2 : (n-1,) time-mean squared current over each interval [A^2]
    c_j_per_k, ha_w_per_k, r0_ohm : cell heat capacity [J/K], conductance to ambient [W/K],
        ohmic resistance [Ohm]
    t_amb_c, t0_c : ambient and initial cell temperature [C]

    Exact for piecewise-constant heat input: with u = T - T_amb, b = hA/C,
    u(t_{k+1}) = e^{-b dt} u(t_k) + (1 - e^{-b dt}) I_k^2 R0 / hA. Evaluated as a cumulative
    sum in chunks of at most 300 time constants (no overflow of e^{b t}).
    """
    t_s = np.asarray(t_s, dtype=float)
    g = np.asarray(i2_a2, dtype=float) * r0_ohm / ha_w_per_k
    b = ha_w_per_k / c_j_per_k
    u = np.empty(t_s.size)
    u[0] = t0_c - t_amb_c
    start = 0
    while start < t_s.size - 1:
        # chunk [start, stop]: keep b * (t - t_start) <= 300
        stop = int(np.searchsorted(t_s, t_s[start] + 300.0 / b, side="right")) - 1
        stop = min(max(stop, start + 1), t_s.size - 1)
        tau = t_s[start:stop + 1] - t_s[start]
        decay = np.exp(-b * tau)                       # P_k relative to chunk start
        grow = np.exp(b * tau[1:])                     # 1 / P_{k+1}
        incr = (np.exp(-b * np.diff(tau)) * -1.0 + 1.0) * g[start:stop] * grow
        u[start + 1:stop + 1] = decay[1:] * (u[start] + np.cumsum(incr))
        start = stop
    return u + t_amb_c


# ----------------------------------------------------------------------------- data prep


def thermal_inputs(frame: pd.DataFrame, resample_dt_s: float) -> dict:
    """Records thinned to at most one per ``resample_dt_s`` [s] with the exact interval-mean
    I^2 of the zero-order-hold current (so thinning loses no heat)."""
    t = frame["test_time_s"].to_numpy(dtype=float)
    i = frame["current_a"].to_numpy(dtype=float)
    energy = np.concatenate([[0.0], np.cumsum(i[:-1] ** 2 * np.diff(t))])  # int I^2 dt [A^2 s]
    if resample_dt_s and resample_dt_s > 0:
        _, keep = np.unique(np.floor((t - t[0]) / resample_dt_s), return_index=True)
        keep = np.union1d(keep, [t.size - 1])
    else:
        keep = np.arange(t.size)
    tk = t[keep]
    dt = np.diff(tk)
    ok = dt > 0
    keep = np.concatenate([[keep[0]], keep[1:][ok]])
    tk = t[keep]
    i2 = np.diff(energy[keep]) / np.diff(tk)
    return {"t_s": tk, "i2_a2": i2, "temp_c": frame["temperature_c"].to_numpy(dtype=float)[keep],
            "current_a": i[keep]}


def voltage_edges(frame: pd.DataFrame, min_delta_a: float, max_dt_s: float):
    """Current steps between consecutive records at most ``max_dt_s`` apart: (dI [A], dV [V])."""
    t = frame["test_time_s"].to_numpy(dtype=float)
    i = frame["current_a"].to_numpy(dtype=float)
    v = frame["voltage_v"].to_numpy(dtype=float)
    d_i, d_v, d_t = np.diff(i), np.diff(v), np.diff(t)
    mask = (np.abs(d_i) >= min_delta_a) & (d_t <= max_dt_s) & (d_t > 0)
    return d_i[mask], d_v[mask]


def describe_test(frame: pd.DataFrame, rest_current_a: float) -> dict:
    """Ambient estimate and peak current of one test, used to select the 40 °C high-rate tests.

    The ambient estimate is the 5th percentile of the cell temperature while at rest: in a
    chamber the cell relaxes towards the chamber temperature from above and never below it.
    """
    cur = frame["current_a"].to_numpy()
    temp = frame["temperature_c"].to_numpy()
    rest = np.abs(cur) <= rest_current_a
    pool = temp[rest] if rest.sum() >= 10 else temp
    return {"ambient_estimate_c": float(np.percentile(pool, 5)),
            "peak_current_a": float(np.max(np.abs(cur))),
            "duration_s": float(frame["test_time_s"].iloc[-1] - frame["test_time_s"].iloc[0]),
            "n_records": int(len(frame))}


def select_tests(described: dict, selection: dict) -> tuple[list, list]:
    """Split ``{path: description}`` into (selected paths, [(path, reason)])."""
    chosen, rejected = [], []
    for path, d in described.items():
        reasons = []
        if abs(d["ambient_estimate_c"] - selection["ambient_c"]) > selection["ambient_tolerance_c"]:
            reasons.append(f"ambient {d['ambient_estimate_c']:.1f} C is not within "
                           f"{selection['ambient_tolerance_c']} K of {selection['ambient_c']} C")
        if d["peak_current_a"] < selection["min_peak_current_a"]:
            reasons.append(f"peak |I| {d['peak_current_a']:.1f} A < {selection['min_peak_current_a']} A (not high-rate)")
        (rejected.append((path, "; ".join(reasons))) if reasons else chosen.append(path))
    return chosen, rejected


# ----------------------------------------------------------------------------- fit


@dataclass
class FitResult:
    c_j_per_k: float
    ha_w_per_k: float
    r0_ohm: float
    rmse_c: float
    ci: dict           # name -> (low, high)
    stderr: dict       # name -> standard error
    covariance: list   # 3x3 covariance of (C [J/K], hA [W/K], R0 [Ohm]), from the same Jacobian
    nuisance: list     # per test: {t_amb_c, t0_c}
    fitted_c: list     # per test: fitted temperature at the thinned records
    n_thermal: int
    n_edges: int
    edge_rms_v: float
    confidence_level: float
    success: bool
    message: str


_SCALE = np.array([100.0, 0.1, 0.01])  # C [J/K], hA [W/K], R0 [Ohm]: unit-order unknowns


def fit_cell(tests: list[dict], d_i, d_v, fit_cfg: dict) -> FitResult:
    """Joint least-squares fit of C, hA, R0 (+ T_amb, T0 per test) to the temperature records
    of ``tests`` (from :func:`thermal_inputs`) and the voltage steps ``d_i``, ``d_v``."""
    d_i, d_v = np.asarray(d_i, float), np.asarray(d_v, float)
    if d_i.size == 0:
        raise ValueError(
            "no current step with |dI| >= edge_min_delta_a between records at most edge_max_dt_s apart: "
            "R0 is not identifiable from temperature alone (only R0/C and hA/C are); use a pulse test "
            "logged at step transitions or raise battery.p42a.fit.edge_max_dt_s")
    r0_guess = float(np.median(d_v / d_i))
    if not r0_guess > 0:
        raise ValueError(f"voltage steps give a non-positive resistance ({r0_guess:.4g} Ohm): "
                         "check the current sign convention")
    x0 = [fit_cfg["initial_c_j_per_k"] / _SCALE[0], fit_cfg["initial_ha_w_per_k"] / _SCALE[1], r0_guess / _SCALE[2]]
    for test in tests:
        x0 += [float(np.percentile(test["temp_c"], 5)), float(np.median(test["temp_c"][:5]))]
    x0 = np.array(x0)
    lower = np.concatenate([[1e-6, 1e-6, 1e-6], np.full(2 * len(tests), -np.inf)])

    def unpack(x):
        return x[0] * _SCALE[0], x[1] * _SCALE[1], x[2] * _SCALE[2]

    def model(x):
        c, ha, r0 = unpack(x)
        return [simulate_temperature_c(t["t_s"], t["i2_a2"], c, ha, r0, x[3 + 2 * j], x[4 + 2 * j])
                for j, t in enumerate(tests)]

    def residuals(x, sd_t, sd_v):
        res_t = np.concatenate([m - t["temp_c"] for m, t in zip(model(x), tests)]) / sd_t
        res_v = (unpack(x)[2] * d_i - d_v) / sd_v
        return np.concatenate([res_t, res_v])

    sd_t = 0.2
    sd_v = max(float(np.std(d_v - r0_guess * d_i)), 1e-5)
    sol = None
    for _ in range(2):  # fit, re-estimate each group's noise, refit
        sol = optimize.least_squares(residuals, x0, args=(sd_t, sd_v), bounds=(lower, np.inf),
                                     x_scale="jac", method="trf")
        x0 = sol.x
        fitted = model(sol.x)
        res_t = np.concatenate([m - t["temp_c"] for m, t in zip(fitted, tests)])
        res_v = unpack(sol.x)[2] * d_i - d_v
        sd_t = max(float(np.sqrt(np.mean(res_t ** 2))), 1e-6)
        sd_v = max(float(np.sqrt(np.mean(res_v ** 2))), 1e-6)
    sol = optimize.least_squares(residuals, x0, args=(sd_t, sd_v), bounds=(lower, np.inf),
                                 x_scale="jac", method="trf")
    fitted = model(sol.x)
    res_t = np.concatenate([m - t["temp_c"] for m, t in zip(fitted, tests)])
    m_obs, n_par = sol.fun.size, sol.x.size
    dof = max(m_obs - n_par, 1)
    s2 = float(np.sum(sol.fun ** 2) / dof)
    jac = sol.jac
    cov = s2 * np.linalg.pinv(jac.T @ jac)
    level = float(fit_cfg["confidence_level"])
    tq = float(stats.t.ppf(0.5 + level / 2.0, dof))
    names = ["c_j_per_k", "ha_w_per_k", "r0_ohm"]
    values = dict(zip(names, unpack(sol.x)))
    se = {n: float(np.sqrt(cov[k, k]) * _SCALE[k]) for k, n in enumerate(names)}
    ci = {n: (values[n] - tq * se[n], values[n] + tq * se[n]) for n in names}
    cov_phys = cov[:3, :3] * np.outer(_SCALE, _SCALE)
    cov_phys = 0.5 * (cov_phys + cov_phys.T)
    return FitResult(
        c_j_per_k=values["c_j_per_k"], ha_w_per_k=values["ha_w_per_k"], r0_ohm=values["r0_ohm"],
        rmse_c=float(np.sqrt(np.mean(res_t ** 2))), ci=ci, stderr=se, covariance=cov_phys.tolist(),
        nuisance=[{"t_amb_c": float(sol.x[3 + 2 * j]), "t0_c": float(sol.x[4 + 2 * j])} for j in range(len(tests))],
        fitted_c=fitted, n_thermal=int(res_t.size), n_edges=int(d_i.size),
        edge_rms_v=float(np.sqrt(np.mean((values["r0_ohm"] * d_i - d_v) ** 2))),
        confidence_level=level, success=bool(sol.success), message=str(sol.message),
    )


def identify(paths, p42a_cfg: dict, log=None) -> tuple[FitResult, dict, list, list, list]:
    """Read, describe and select the tests among ``paths``, then fit.

    Returns (fit, descriptions, selected paths, rejected [(path, reason)], thermal inputs).
    """
    from ..data.p42a import read_arbin

    sel, fit_cfg = p42a_cfg["selection"], p42a_cfg["fit"]
    frames, described = {}, {}
    for path in paths:
        frame = read_arbin(path)
        frames[str(path)] = frame
        described[str(path)] = {**describe_test(frame, sel["rest_current_a"]), "sign_check": frame.attrs["sign_check"]}
        if log:
            log.info("%s: %s", path, described[str(path)])
    chosen, rejected = select_tests(described, sel)
    for path, why in rejected:
        if log:
            log.info("not used: %s (%s)", path, why)
    if not chosen:
        detail = "; ".join(f"{p}: {why}" for p, why in rejected)
        raise ValueError(f"no {sel['ambient_c']} C high-rate test among the P42A files ({detail})")
    tests = [thermal_inputs(frames[p], fit_cfg["resample_dt_s"]) for p in chosen]
    edges = [voltage_edges(frames[p], fit_cfg["edge_min_delta_a"], fit_cfg["edge_max_dt_s"]) for p in chosen]
    d_i = np.concatenate([e[0] for e in edges])
    d_v = np.concatenate([e[1] for e in edges])
    fit = fit_cell(tests, d_i, d_v, fit_cfg)
    return fit, described, chosen, rejected, tests


# ----------------------------------------------------------------------------- stage


def fit_document(fit: FitResult, described: dict, chosen: list, rejected: list, files: dict, data_origin: str,
                 p42a_cfg: dict) -> dict:
    """The ``p42a_fit.json`` content (readable by ``plant.parameters.read_cell_params``)."""
    pct = int(round(fit.confidence_level * 100))
    doc = {
        "c_j_per_k": fit.c_j_per_k,
        "ha_w_per_k": fit.ha_w_per_k,
        "r0_ohm": fit.r0_ohm,
        "rmse_c": fit.rmse_c,
        f"c_j_per_k_ci{pct}": list(fit.ci["c_j_per_k"]),
        f"ha_w_per_k_ci{pct}": list(fit.ci["ha_w_per_k"]),
        f"r0_ohm_ci{pct}": list(fit.ci["r0_ohm"]),
        "stderr": fit.stderr,
        # Parameter covariance of (C, hA, R0) in J/K, W/K, Ohm (the stderr above are the roots of
        # its diagonal); the uncertainty stage draws the cell from it.
        "covariance_order": ["c_j_per_k", "ha_w_per_k", "r0_ohm"],
        "covariance": fit.covariance,
        "confidence_level": fit.confidence_level,
        "time_constant_s": fit.c_j_per_k / fit.ha_w_per_k,
        "data_origin": data_origin,
        "source": ("P42A 40 C high-rate test(s), lumped model C dT/dt = I^2 R0 - hA (T - T_amb), "
                   "scipy.optimize.least_squares on temperature + voltage steps (ventreserve.battery.p42a_fit)"),
        "model": "C dT/dt = I^2 R0 - hA (T - T_amb); zero-order hold of logged current",
        "n_thermal_records": fit.n_thermal,
        "n_voltage_steps": fit.n_edges,
        "voltage_step_rms_v": fit.edge_rms_v,
        "optimizer": {"success": fit.success, "message": fit.message},
        "files_used": [{"path": p, "sha256": files[p].sha256, "origin": files[p].origin, **described[p],
                        **fit.nuisance[j]} for j, p in enumerate(chosen)],
        "files_rejected": [{"path": p, "sha256": files[p].sha256, "reason": why} for p, why in rejected],
        "selection": p42a_cfg["selection"],
        "fit_settings": p42a_cfg["fit"],
    }
    return doc


def run_stage(params, input, output, log_path, rule="p42a_fit"):
    """Snakemake entry point: fit, ``p42a_fit.json``, trace for the figure, ledger records."""
    with stage_logger("p42a_fit", log_path) as log:
        cfg = params["battery"]["p42a"]
        files, origin, manifest = raw.read_manifest(input.manifest, "p42a")
        if origin == "synthetic":
            log.warning("P42A data are the EMBEDDED SYNTHETIC SAMPLE (%s): the fit is not the paper's data",
                        manifest.get("note", ""))
        by_path = {str(f.path): f for f in files}
        fit, described, chosen, rejected, tests = identify(list(by_path), cfg, log)
        used_origin = ledger.combine_origins(*(by_path[p].origin for p in chosen))
        log.info("fit: C=%.2f J/K hA=%.4f W/K R0=%.3f mOhm RMSE=%.3f K (%d records, %d voltage steps, %s)",
                 fit.c_j_per_k, fit.ha_w_per_k, fit.r0_ohm * 1e3, fit.rmse_c, fit.n_thermal, fit.n_edges,
                 fit.message)
        doc = fit_document(fit, described, chosen, rejected, by_path, used_origin, cfg)
        trace = pd.concat([pd.DataFrame({
            "file": Path(p).name, "test_time_s": t["t_s"], "current_a": t["current_a"],
            "t_meas_c": t["temp_c"], "t_fit_c": fit.fitted_c[j]}) for j, (p, t) in enumerate(zip(chosen, tests))],
            ignore_index=True)
        trace["residual_c"] = trace["t_meas_c"] - trace["t_fit_c"]
        ledger.write_table_parquet(output.trace, trace, used_origin)
        ledger.write_json(output.fit, doc)

        lo = {k: v[0] for k, v in fit.ci.items()}
        hi = {k: v[1] for k, v in fit.ci.items()}
        ci_note = f"{int(round(fit.confidence_level * 100))}% interval from the Jacobian"
        numbers = [
            ("p42a.c_j_per_k", fit.c_j_per_k, "J/K"),
            ("p42a.ha_w_per_k", fit.ha_w_per_k, "W/K"),
            ("p42a.r0_mohm", fit.r0_ohm * 1e3, "mOhm"),
            ("p42a.rmse_c", fit.rmse_c, "K", "temperature RMSE of the fitted model"),
            ("p42a.c_j_per_k_ci_low", lo["c_j_per_k"], "J/K", ci_note),
            ("p42a.c_j_per_k_ci_high", hi["c_j_per_k"], "J/K", ci_note),
            ("p42a.ha_w_per_k_ci_low", lo["ha_w_per_k"], "W/K", ci_note),
            ("p42a.ha_w_per_k_ci_high", hi["ha_w_per_k"], "W/K", ci_note),
            ("p42a.r0_mohm_ci_low", lo["r0_ohm"] * 1e3, "mOhm", ci_note),
            ("p42a.r0_mohm_ci_high", hi["r0_ohm"] * 1e3, "mOhm", ci_note),
            ("p42a.time_constant_s", fit.c_j_per_k / fit.ha_w_per_k, "s", "C / hA"),
            ("p42a.temperature_c", float(np.mean([n["t_amb_c"] for n in fit.nuisance])), "degC",
             "fitted chamber temperature of the selected tests (mean)"),
            ("p42a.n_tests", len(chosen), "1", "40 C high-rate tests used"),
            ("p42a.n_records", fit.n_thermal, "1"),
            ("p42a.n_voltage_steps", fit.n_edges, "1"),
        ]
        records = ledger.make_records(STAGE, rule, numbers, inputs=[input.manifest, *chosen],
                                      params={"p42a": cfg}, data_origin=used_origin)
        ledger.write_stage_numbers(output.numbers, records)
        log.info("wrote %s, %s, %s (data_origin=%s)", output.fit, output.trace, output.numbers, used_origin)


def load_fit(path) -> dict:
    return json.loads(Path(path).read_text())
