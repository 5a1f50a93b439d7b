"""The stress-case event under every hour of a weather year, and the per-site reduction.

Each hour of a site is one scenario: the Section 5.1 stress-case drive (same duty cycle,
initial state, compressor command and thermostat; ``ventreserve.plant.scenario``) run with
that hour's ambient dry-bulb and cabin irradiance held for the whole drive. All hours and
both fresh-air floors of a site are one batch of the vectorised plant.
"""

from __future__ import annotations

import numpy as np

from ..plant import bus
from ..plant.model import simulate
from ..plant.scenario import StressCase, duty_cycle_power_w, initial_state


def cabin_irradiance_w_per_m2(ghi_w_per_m2, ghi_to_cabin_factor: float):
    """Irradiance the plant's effective solar areas multiply [W/m2].

    The plant's ``g_sol_w_per_m2`` is a horizontal irradiance (the paper's 800 W/m2 stress
    case is a NASA POWER ``ALLSKY_SFC_SW_DWN``-type value, and the cabin's effective solar
    areas are calibrated against it), so the transposition is a documented factor on GHI
    (config ``atlas.ghi_to_cabin_factor``, 1.0 keeps the calibration's own definition).
    """
    return np.asarray(ghi_w_per_m2, dtype=float) * float(ghi_to_cabin_factor)


def _simulate_hours(params, case: StressCase, t_amb_c, g_sol_w_per_m2, fresh_fractions, outputs) -> tuple[dict, int]:
    """One plant batch of every (floor, hour); scenario j = floor (j // hours), hour (j % hours)."""
    t_amb_c = np.asarray(t_amb_c, dtype=float)
    g_sol = np.asarray(g_sol_w_per_m2, dtype=float)
    if t_amb_c.shape != g_sol.shape or t_amb_c.ndim != 1:
        raise ValueError(f"ambient {t_amb_c.shape} and irradiance {g_sol.shape} must be equal 1-D hour arrays")
    f = np.asarray(fresh_fractions, dtype=float)
    hours = t_amb_c.size
    batch = hours * f.size
    # Rows of the batch, constant in time.
    t_row = np.tile(t_amb_c, f.size)
    g_row = np.tile(g_sol, f.size)
    f_row = np.repeat(f, hours)
    power_col = duty_cycle_power_w(case, params.dt_s)[:, None]
    out = simulate(params, initial_state(case, batch), case.compressor_command, f_row, t_row, g_row, power_col,
                   mode=bus.SHARED, outputs=outputs)
    return out, f.size


def hourly_peaks_c(params, case: StressCase, t_amb_c, g_sol_w_per_m2, fresh_fractions) -> np.ndarray:
    """Peak pack temperature [C] of the stress-case drive for every (floor, hour).

    ``t_amb_c`` and ``g_sol_w_per_m2`` are (hours,); returns (len(fresh_fractions), hours).
    One plant batch of ``hours * len(fresh_fractions)`` scenarios.
    """
    out, n_floors = _simulate_hours(params, case, t_amb_c, g_sol_w_per_m2, fresh_fractions, ["t_b_c"])
    return out["t_b_c"].max(axis=0).reshape(n_floors, -1)


def hourly_event(params, case: StressCase, t_amb_c, g_sol_w_per_m2, fresh_fractions) -> dict:
    """Peak pack temperature and the bus's rationing of the battery, for every (floor, hour).

    Returns ``t_b_peak_c`` [C] and ``battery_short_w_max`` [W], each (len(fresh_fractions),
    hours): the largest shortfall over the drive of the delivered battery bus below the
    battery's request, ``max_t(q_bat_req_w - q_bat_w)``. It is 0 exactly when the cabin-priority
    rule never had to ration the battery, i.e. the bus carried the cabin's request (fresh-air
    load included) and the battery's together: then the pack's trajectory does not depend on
    the fresh-air floor at all (the paper's shared-bus rule: the residual max[0, Q_bus - Q_cab] left
    for the battery binds only when it is short of the request).
    Same batch as :func:`hourly_peaks_c`, with the two battery flows kept.
    """
    out, n_floors = _simulate_hours(params, case, t_amb_c, g_sol_w_per_m2, fresh_fractions,
                                    ["t_b_c", "q_bat_req_w", "q_bat_w"])
    short_w = (out["q_bat_req_w"] - out["q_bat_w"]).max(axis=0)
    return {"t_b_peak_c": out["t_b_c"].max(axis=0).reshape(n_floors, -1),
            "battery_short_w_max": short_w.reshape(n_floors, -1)}


def floor_decides(peak_compliant_c, peak_low_c, limit_c: float) -> np.ndarray:
    """Hours in which the floor decides the crossing: over ``limit_c`` at the compliant floor,
    not over it at the low floor."""
    return (np.asarray(peak_compliant_c, dtype=float) > limit_c) & ~(np.asarray(peak_low_c, dtype=float) > limit_c)


def site_summary(peak_compliant_c, peak_low_c, limit_c: float, quantiles=(0.50, 0.95)) -> dict:
    """Hours over the limit at each floor, hours where the floor decides, reserve-lost quantiles.

    ``hours_erosion_decides``: the compliant floor carries the pack over ``limit_c`` and the low
    floor does not. Reserve lost [K] per hour = peak at the compliant floor - peak at the low
    floor; quantiles over all hours of the site.
    """
    hi = np.asarray(peak_compliant_c, dtype=float)
    lo = np.asarray(peak_low_c, dtype=float)
    over_hi = hi > limit_c
    over_lo = lo > limit_c
    lost = hi - lo
    q = np.quantile(lost, quantiles)
    return {
        "hours": int(hi.size),
        "hours_over_limit_compliant": int(over_hi.sum()),
        "hours_over_limit_low_floor": int(over_lo.sum()),
        "hours_erosion_decides": int(floor_decides(hi, lo, limit_c).sum()),
        "reserve_lost_k_p50": float(q[0]),
        "reserve_lost_k_p95": float(q[1]),
    }


def ambient_onset(t_amb_c, g_cab_w_per_m2, peak_compliant_c, peak_low_c, battery_short_compliant_w,
                  battery_short_low_w, mild_t_amb_max_c: float, limit_c: float) -> dict:
    """Where in ambient the coupling appears, over all hours given (the paper's Discussion:
    "In mild conditions the coupling is hidden because the cooling bus carries excess capacity").

    Mild hours are those with ambient at or below ``mild_t_amb_max_c``. An hour *rations* the
    battery when the bus delivers less than the battery's request at some step at the
    compliant floor (``battery_short_compliant_w > 0``); it *loses reserve* when its peak at the
    compliant floor is above its peak at the low floor. Both tests are exact (no tolerance):
    an unrationed battery follows the same arithmetic at both floors, bit for bit. The
    ``*_t_amb_min_c`` / ``*_min_w_per_m2`` entries are None when no hour qualifies.
    """
    t = np.asarray(t_amb_c, dtype=float)
    g = np.asarray(g_cab_w_per_m2, dtype=float)
    hi, lo = np.asarray(peak_compliant_c, dtype=float), np.asarray(peak_low_c, dtype=float)
    short_hi = np.asarray(battery_short_compliant_w, dtype=float)
    short_lo = np.asarray(battery_short_low_w, dtype=float)
    mild = t <= mild_t_amb_max_c
    rationed = short_hi > 0.0
    lost = hi - lo
    loses = lost > 0.0
    decides = floor_decides(hi, lo, limit_c)

    def lowest(values, where):
        return float(values[where].min()) if where.any() else None

    return {
        "hours": int(t.size),
        "mild_hours": int(mild.sum()),
        "mild_reserve_lost_k_max": float(lost[mild].max()) if mild.any() else 0.0,
        "mild_battery_short_w_max": float(max(short_hi[mild].max(), short_lo[mild].max())) if mild.any() else 0.0,
        "hours_rationed": int(rationed.sum()),
        "hours_reserve_lost": int(loses.sum()),
        "hours_reserve_lost_without_rationing": int((loses & ~rationed).sum()),
        "rationing_t_amb_min_c": lowest(t, rationed),
        "reserve_lost_t_amb_min_c": lowest(t, loses),
        "hours_erosion_decides": int(decides.sum()),
        "erosion_decides_t_amb_min_c": lowest(t, decides),
        "erosion_decides_g_cab_min_w_per_m2": lowest(g, decides),
    }
