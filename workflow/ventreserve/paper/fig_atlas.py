"""Figures of the reserve-erosion atlas (issue 15).

``atlas.pdf``: sites ranked by the hours in which the air-quality-compliant floor, but not
the low floor, carries the pack over the limit, with the distribution of the reserve lost
over each site's hours. ``atlas_ambient.pdf``: every hour of every site against its ambient:
the reserve lost and where the bus starts to ration the battery (the paper's Discussion: "in
mild conditions the coupling is hidden because the cooling bus carries excess capacity").
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import ledger
from ..atlas.erosion import floor_decides
from ..logs import stage_logger
from . import style

TEXT_WIDTH_IN = 390.0 / 72.27  # paper text width 390 pt


def rank_sites(summary: pd.DataFrame) -> pd.DataFrame:
    """Sites ordered by erosion hours, then hours over the limit, then the 95th-percentile reserve lost.

    Records of different length are not comparable hour for hour, so the sites are ranked
    within groups of equal record length, the longest (the weather years) first.
    """
    return summary.sort_values(["hours", "hours_erosion_decides", "hours_over_limit_compliant", "reserve_lost_k_p95"],
                               ascending=False, kind="stable").reset_index(drop=True)


def draw(summary: pd.DataFrame, hourly: pd.DataFrame, labels: dict, f_hi: float, f_lo: float, limit_c: float,
         data_origin: str):
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    style.apply()
    ranked = rank_sites(summary)
    n = len(ranked)
    # Saved with a tight bounding box (0.1 in pad each side): the drawing is 0.2 in narrower
    # (and a margin) than the text width so that the placed figure is not scaled down (fonts stay >= 7 pt).
    width_in, height_in = TEXT_WIDTH_IN - 0.25, 1.5 + 0.16 * n
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(width_in, height_in), sharey=True)
    names = [labels.get(s, s) for s in ranked.site]
    label_in = 0.15 + 0.06 * max(len(x) for x in names)  # 7 pt tick labels, <= 0.06 in per character
    left = min(0.5, label_in / width_in)
    fig.subplots_adjust(left=left, right=0.96, wspace=0.08, bottom=0.9 / height_in, top=1.0 - 0.55 / height_in)
    y = list(range(n))[::-1]  # rank 1 at the top
    # A rule between groups of different record length (weather years / short windows).
    for k in range(1, n):
        if ranked.hours.iloc[k] != ranked.hours.iloc[k - 1]:
            for ax in (ax_a, ax_b):
                ax.axhline(y[k] + 0.5, color=style.NEUTRAL_GREY, lw=0.8, ls="--")
            ax_b.text(0.98, y[k] + 0.55, f"below: {ranked.hours.iloc[k]}-h records", transform=ax_b.get_yaxis_transform(),
                      ha="right", va="bottom", fontsize=7, color=style.NEUTRAL_GREY)
    over = ax_a.barh(y, ranked.hours_over_limit_compliant, color=style.RISK_RED, alpha=0.25, height=0.75)
    decides = ax_a.barh(y, ranked.hours_erosion_decides, color=style.RISK_RED, height=0.45)
    for yi, h in zip(y, ranked.hours_erosion_decides):
        ax_a.text(h, yi, f" {h}", va="center", ha="left", fontsize=7)
    ax_a.set_xlabel("hours of the record", fontsize=7)
    ax_a.tick_params(axis="x", labelsize=7)
    ax_a.set_xlim(0, max(1.0, float(ranked.hours_over_limit_compliant.max())) * 1.25)

    groups = [hourly.loc[hourly.site == s, "reserve_lost_k"].to_numpy() for s in ranked.site]
    ax_b.boxplot(groups, positions=y, orientation="horizontal", whis=(5, 95), widths=0.6, showfliers=False,
                 medianprops={"color": style.BATTERY_BLUE}, boxprops={"color": style.NEUTRAL_GREY},
                 whiskerprops={"color": style.NEUTRAL_GREY}, capprops={"color": style.NEUTRAL_GREY})
    (p95,) = ax_b.plot(ranked.reserve_lost_k_p95, y, "v", color=style.RISK_RED, ms=3.5)
    ax_b.axvline(0.0, color=style.NEUTRAL_GREY, lw=0.8)
    # Right-aligned with the panel: a centred label would run past the figure's right edge.
    ax_b.set_xlabel(f"reserve lost per hour [K]:\npeak T_b(f = {f_hi:.2f}) − peak T_b(f = {f_lo:.2f})",
                    fontsize=7, loc="right")
    ax_b.tick_params(axis="x", labelsize=7)
    ax_b.tick_params(axis="y", labelleft=False)
    for ax, label in ((ax_a, "(a)"), (ax_b, "(b)")):
        ax.text(-0.02, 1.01, label, transform=ax.transAxes, fontsize=10, weight="bold", ha="right", va="bottom")
    # After the boxplot (which sets its own ticks on the shared axis): site names, rank 1 on top.
    ax_a.set_yticks(y)
    ax_a.set_yticklabels(names, fontsize=7)
    ax_a.set_ylim(-0.7, n - 0.3)
    box = Patch(facecolor="none", edgecolor=style.NEUTRAL_GREY)
    fig.legend([over, decides, box, p95],
               [f"(a) > {limit_c:.0f} °C at f = {f_hi:.2f}", f"(a) ... but not at f = {f_lo:.2f}",
                "(b) box 25-75 %, whiskers 5-95 % of hours", "(b) 95th percentile"],
               loc="upper left", bbox_to_anchor=(0.0, 1.0), ncol=2, fontsize=7, frameon=False,
               borderaxespad=0.0, columnspacing=0.8, handlelength=1.5)
    style.mark_synthetic(fig, data_origin)
    return fig


AMBIENT_BIN_K = 1.0  # panel (b): shares per 1 K of ambient, finer than the 3-4 K the onset spans


def ambient_shares(hourly: pd.DataFrame, limit_c: float, bin_k: float = AMBIENT_BIN_K) -> pd.DataFrame:
    """Per ambient bin (lower edge ``t_amb_c``): hours, and the share of them in which the bus
    rations the battery at each floor and in which the floor decides the crossing."""
    edge = np.floor(hourly.t_amb_c.to_numpy() / bin_k) * bin_k
    frame = pd.DataFrame({
        "t_amb_c": edge,
        "rationed_compliant": hourly.battery_short_w_max_compliant.to_numpy() > 0.0,
        "rationed_low_floor": hourly.battery_short_w_max_low_floor.to_numpy() > 0.0,
        "floor_decides": floor_decides(hourly.t_b_peak_compliant_c, hourly.t_b_peak_low_floor_c, limit_c),
    })
    shares = frame.groupby("t_amb_c").mean()
    shares.insert(0, "hours", frame.groupby("t_amb_c").size())
    return shares.reset_index()


def draw_ambient(hourly: pd.DataFrame, f_hi: float, f_lo: float, limit_c: float, mild_t_amb_max_c: float,
                 rationing_t_amb_min_c: float | None, data_origin: str):
    """(a) reserve lost per hour against its ambient, hours in which the bus rations the battery
    marked; (b) per 1 K of ambient, the share of hours rationed at each floor and decided by the floor."""
    fig, (ax_a, ax_b) = style.figure(3.9, nrows=2, sharex=True)
    rationed = hourly.battery_short_w_max_compliant.to_numpy() > 0.0
    t = hourly.t_amb_c.to_numpy()
    lost = hourly.reserve_lost_k.to_numpy()
    ax_a.scatter(t[~rationed], lost[~rationed], s=2, color=style.NEUTRAL_GREY, alpha=0.4, lw=0, rasterized=True,
                 label=f"bus never short of the battery's request (f = {f_hi:.2f})")
    ax_a.scatter(t[rationed], lost[rationed], s=2, color=style.RISK_RED, alpha=0.5, lw=0, rasterized=True,
                 label=f"bus rations the battery (f = {f_hi:.2f})")
    ax_a.set_ylabel(f"reserve lost [K]:\npeak T_b(f = {f_hi:.2f}) − (f = {f_lo:.2f})")
    ax_a.legend(loc="upper left", markerscale=4, frameon=False)

    shares = ambient_shares(hourly, limit_c)
    ax_b.step(shares.t_amb_c + AMBIENT_BIN_K / 2, shares.rationed_compliant, where="mid", color=style.RISK_RED,
              label=f"bus rations the battery, f = {f_hi:.2f}")
    ax_b.step(shares.t_amb_c + AMBIENT_BIN_K / 2, shares.rationed_low_floor, where="mid", color=style.BATTERY_BLUE,
              ls="--", label=f"bus rations the battery, f = {f_lo:.2f}")
    ax_b.bar(shares.t_amb_c + AMBIENT_BIN_K / 2, shares.floor_decides, width=AMBIENT_BIN_K * 0.9,
             color=style.RISK_RED, alpha=0.35, label=f"floor decides the {limit_c:.0f} °C crossing")
    ax_b.set_ylabel(f"share of the hours\nin each {AMBIENT_BIN_K:.0f} K of ambient")
    ax_b.set_ylim(0.0, 1.05)
    ax_b.set_xlabel(style.label("ambient dry-bulb temperature of the hour", "°C"))
    ax_b.legend(loc="upper left", frameon=False)
    for ax in (ax_a, ax_b):
        ax.axvspan(float(np.min(t)), mild_t_amb_max_c, color=style.HEALTH_GREEN, alpha=0.08, lw=0)
    ax_a.text(mild_t_amb_max_c, 0.5, f"mild: ≤ {mild_t_amb_max_c:g} °C\n(comfort set-point) ", ha="right",
              va="center", transform=ax_a.get_xaxis_transform(), color=style.HEALTH_GREEN,
              fontsize=style.SMALL_FONT_PT)
    if rationing_t_amb_min_c is not None:
        for ax in (ax_a, ax_b):
            ax.axvline(rationing_t_amb_min_c, color=style.RISK_RED, lw=0.8, ls=":")
        ax_b.text(rationing_t_amb_min_c, 0.5, f"first rationed \nhour: {rationing_t_amb_min_c:g} °C ", ha="right",
                  va="center", transform=ax_b.get_xaxis_transform(), color=style.RISK_RED,
                  fontsize=style.SMALL_FONT_PT)
    style.panel_label(ax_a, "a")
    style.panel_label(ax_b, "b")
    style.mark_synthetic(fig, data_origin)
    return fig


def run_stage(params, input, output, log_path):
    with stage_logger("atlas_figure", log_path) as log:
        summary = pd.read_csv(input.summary)
        hourly = pd.read_parquet(input.hourly)
        labels = dict(zip(hourly.site, hourly.label))
        records = ledger.read_stage_numbers(input.numbers)
        origin = ledger.combine_origins(*(r["data_origin"] for r in records))
        atlas = params["atlas"]
        fig = draw(summary, hourly, labels, atlas["compliant_fresh_fraction"], atlas["low_fresh_fraction"],
                   params["mechanism"]["battery_limit_c"], origin)
        style.save(fig, output.pdf, output.png)
        log.info("wrote %s and %s (data_origin=%s, %d sites)", output.pdf, output.png, origin, len(summary))
        values = {r["key"]: r["value"] for r in records}
        fig = draw_ambient(hourly, atlas["compliant_fresh_fraction"], atlas["low_fresh_fraction"],
                           params["mechanism"]["battery_limit_c"], values["atlas.mild.t_amb_max_c"],
                           values.get("atlas.onset.rationing_t_amb_min_c"), origin)
        style.save(fig, output.ambient_pdf, output.ambient_png)
        log.info("wrote %s and %s (%d hours)", output.ambient_pdf, output.ambient_png, len(hourly))
