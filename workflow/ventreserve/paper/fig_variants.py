"""Figure: the mechanism variants (paper Sec. 6, Discussion): the stress-case fresh-air sweep
on plant variants. (a) peak battery temperature against the fresh-air floor, each variant's
own air-quality-compliant floor marked; (b) the peak's rise with the floor; (c) the battery's
mean cooling bus. The chain (more fresh air, less battery bus, a hotter pack) is the slope;
the boundary is where each curve meets 40 C and where its compliant floor sits."""

from __future__ import annotations

import pandas as pd

from .. import ledger
from ..logs import stage_logger
from . import style

# One colour per parameter family (the case name's stem), solid for the lower and dashed for the higher value.
FAMILY_COLOURS = {"compressor_map": style.RISK_RED, "allocator_gains": style.AMBER, "pack_heat_capacity":
                  style.BATTERY_BLUE, "pack_r0": "#7B4EA3", "cabin_volume": style.HEALTH_GREEN,
                  "occupants": "#2A9D9D"}


def family(case: str) -> str:
    """``compressor_map_m20`` -> ``compressor_map``; the nominal is its own family."""
    for name in FAMILY_COLOURS:
        if case.startswith(name):
            return name
    return case


def _style_of(case: str, cases: list) -> dict:
    if case == "nominal":
        return {"color": "black", "lw": 1.6, "ls": "-", "zorder": 5}
    fam = family(case)
    members = [c for c in cases if family(c) == fam]
    ls = "-" if members.index(case) == 0 else "--"
    return {"color": FAMILY_COLOURS.get(fam, style.NEUTRAL_GREY), "lw": 1.0, "ls": ls}


def draw(summary: pd.DataFrame, sweep: pd.DataFrame, limit_c: float, data_origin: str):
    """(a) peak battery temperature, each variant's compliant floor dotted; (b) the peak's rise
    above its value at the grid's lowest fraction (the chain: every curve climbs); (c) the mean
    battery bus (every curve falls). One legend below the panels."""
    fig, (ax_a, ax_b, ax_c) = style.figure(6.4, nrows=3, sharex=True)
    cases = list(summary.case)
    for r in summary.itertuples():
        s = sweep[sweep.case == r.case].sort_values("fresh_fraction")
        kw = _style_of(r.case, cases)
        chain = "" if r.chain_holds else " (chain broken)"
        ax_a.plot(s.fresh_fraction, s.t_b_peak_c, label=r.case.replace("_", " ") + chain, **kw)
        ax_b.plot(s.fresh_fraction, s.t_b_peak_c - s.t_b_peak_c.iloc[0], **kw)
        ax_c.plot(s.fresh_fraction, s.q_bat_mean_w / 1000.0, **kw)
        if pd.notna(r.t_b_peak_at_compliance_c):
            ax_a.plot([r.compliance_fresh_fraction], [r.t_b_peak_at_compliance_c], "o", ms=3.5, color=kw["color"],
                      zorder=6)
    ax_a.axhline(limit_c, color=style.RISK_RED, lw=1.0, ls=":", label=f"{limit_c:.0f} °C limit")
    ax_a.plot([], [], "o", ms=3.5, color=style.NEUTRAL_GREY, label="own compliant floor\n(CO₂ 1000 ppm)")
    ax_a.set_ylabel(style.label("peak battery\ntemperature", "°C"))
    ax_b.set_ylabel(style.label("peak rise above\nits value at the\nlowest f", "K"))
    ax_c.set_ylabel(style.label("mean battery\nbus", "kW"))
    ax_c.set_xlabel("fresh-air fraction f")
    fig.legend(*ax_a.get_legend_handles_labels(), loc="outside lower center", ncol=3, frameon=False,
               fontsize=style.SMALL_FONT_PT)
    for ax, label in ((ax_a, "a"), (ax_b, "b"), (ax_c, "c")):
        style.panel_label(ax, label)
    style.mark_synthetic(fig, data_origin)
    return fig


def run_stage(params, input, output, log_path):
    with stage_logger("mechanism_variants_figure", log_path) as log:
        summary = pd.read_csv(input.summary)
        sweep = pd.read_csv(input.sweep)
        origin = ledger.combine_origins(*sorted(set(summary.data_origin)))
        fig = draw(summary, sweep, float(params["mechanism"]["battery_limit_c"]), origin)
        style.save(fig, output.pdf, output.png)
        log.info("wrote %s and %s (data_origin=%s, %d variants)", output.pdf, output.png, origin, len(summary))
