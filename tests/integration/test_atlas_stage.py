"""The atlas stage end to end on the 16 real EPW files (published cell values), its figure,
and the NASA POWER sites labelled with their origin."""

from __future__ import annotations

import copy
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from ventreserve import ledger
from ventreserve.atlas import stage, weather
from ventreserve.paper import fig_atlas


@pytest.fixture(scope="module")
def atlas_run(tmp_path_factory, repo_root, base_config):
    d = tmp_path_factory.mktemp("atlas")
    cfg = copy.deepcopy(base_config)
    cfg["atlas"]["include_nasa_power_sites"] = False
    params = {k: cfg[k] for k in ("plant", "stress_case", "mechanism", "atlas")}
    params["t_op_set_c"] = cfg["control"]["setpoints"]["t_op_set_c"]
    out = SimpleNamespace(summary=d / "summary.csv", hourly=d / "hourly.parquet", table_tex=d / "atlas.tex",
                          table_csv=d / "atlas.csv", numbers=d / "atlas.json")
    cell = repo_root / "config" / "cell_p42a_published.json"
    stage.run_stage(params, SimpleNamespace(cell=str(cell)), out, d / "atlas.log")
    return d, out, params


def test_summary_has_the_checked_columns_and_every_epw_site(atlas_run):
    _, out, _ = atlas_run
    summary = pd.read_csv(out.summary)
    assert list(summary.columns) == stage.SUMMARY_COLUMNS + ["data_origin"]
    # each site's row: the weakest of the cell's origin (published values) and its weather's (real TMY3)
    assert (summary.data_origin == "published").all()
    assert (pd.read_csv(out.table_csv).data_origin == "published").all()
    assert len(summary) == 16 and set(summary.source) == {"epw_tmy3_real"}
    assert (summary.hours == 8760).all()
    assert (summary.hours_erosion_decides <= summary.hours_over_limit_compliant).all()
    assert (summary.reserve_lost_k_p95 >= summary.reserve_lost_k_p50).all()


def test_hot_desert_sites_erode_more_than_mild_ones(atlas_run):
    # Issue 15's expectation; a plant that said otherwise would fail here (not be tuned).
    summary = pd.read_csv(atlas_run[1].summary).set_index("site")
    hours = {k: summary.loc[[s for s in summary.index if k in s][0], "hours_erosion_decides"]
             for k in ("Phoenix", "Las.Vegas", "San.Francisco", "Chicago")}
    assert min(hours["Phoenix"], hours["Las.Vegas"]) > max(hours["San.Francisco"], hours["Chicago"])


def test_ledger_records_each_site_and_its_origin(atlas_run):
    _, out, _ = atlas_run
    records = {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}
    summary = pd.read_csv(out.summary)
    for row in summary.itertuples():
        key = f"atlas.site.{stage.ledger_slug(row.site)}"
        assert records[f"{key}.weather_origin"]["value"] == "real"
        assert records[f"{key}.weather_origin"]["data_origin"] == "real"
        assert records[f"{key}.hours_erosion_decides"]["value"] == row.hours_erosion_decides
        assert records[f"{key}.reserve_lost_k_p95"]["value"] == pytest.approx(row.reserve_lost_k_p95, rel=1e-5)
        assert records[f"{key}.hours_erosion_decides"]["data_origin"] == "published"  # published cell + real weather
    assert records["atlas.sites"]["value"] == 16


def test_table_and_hourly_distribution(atlas_run):
    _, out, _ = atlas_run
    tex = out.table_tex.read_text()
    assert r"\toprule" in tex and "Phoenix (AZ)" in tex and tex.count(r"\\") == 17
    hourly = pd.read_parquet(out.hourly)
    assert len(hourly) == 16 * 8760
    assert ledger.parquet_data_origin(out.hourly) == "published"  # published cell values x real TMY3
    np.testing.assert_allclose(hourly.reserve_lost_k, hourly.t_b_peak_compliant_c - hourly.t_b_peak_low_floor_c)


def test_figure_is_written_with_ranked_site_labels(atlas_run, tmp_path):
    d, out, params = atlas_run
    png, pdf = tmp_path / "atlas.png", tmp_path / "atlas.pdf"
    ambient_png, ambient_pdf = tmp_path / "atlas_ambient.png", tmp_path / "atlas_ambient.pdf"
    fig_atlas.run_stage({"atlas": params["atlas"], "mechanism": params["mechanism"]},
                        SimpleNamespace(summary=out.summary, hourly=out.hourly, numbers=out.numbers),
                        SimpleNamespace(pdf=pdf, png=png, ambient_pdf=ambient_pdf, ambient_png=ambient_png),
                        tmp_path / "fig.log")
    for path in (pdf, png, ambient_pdf, ambient_png):
        assert path.stat().st_size > 5000, path
    # 140k hours drawn as a raster inside the PDF: the file stays small.
    assert ambient_pdf.stat().st_size < 1_500_000
    # Placed at the paper's 390 pt text width without shrinking (fonts stay at >= 7 pt).
    import matplotlib.image as mpimg

    from ventreserve.paper import style

    width_pt = mpimg.imread(png).shape[1] / style.RC["savefig.dpi"] * 72.27  # the PNG is saved at savefig.dpi
    assert width_pt <= 391.0, width_pt
    ranked = fig_atlas.rank_sites(pd.read_csv(out.summary))
    assert "Phoenix" in ranked.site.iloc[0]


def test_on_real_weather_mild_hours_hide_the_coupling_and_only_rationing_costs_reserve(atlas_run):
    # The paper's Discussion on the 16 real TMY3 years with the published cell values: no hour at or
    # below the comfort set-point loses reserve or is rationed, and no hour loses reserve unless the
    # bus rations the battery. A plant that said otherwise would fail here (not be tuned).
    _, out, params = atlas_run
    records = {r["key"]: r for r in ledger.read_stage_numbers(out.numbers)}
    value = {k: r["value"] for k, r in records.items()}
    assert value["atlas.mild.t_amb_max_c"] == params["t_op_set_c"]
    assert value["atlas.mild.hours"] > 8760  # most hours of 16 years are mild
    assert value["atlas.mild.reserve_lost_k_max"] == 0.0 and value["atlas.mild.battery_short_w_max"] == 0.0
    assert value["atlas.hours_reserve_lost_without_rationing"] == 0
    assert value["atlas.onset.rationing_t_amb_min_c"] > value["atlas.mild.t_amb_max_c"]
    assert value["atlas.hours_erosion_decides_total"] == pd.read_csv(out.summary).hours_erosion_decides.sum() > 0
    assert value["atlas.erosion_decides.t_amb_min_c"] > 35.0
    assert records["atlas.mild.reserve_lost_k_max"]["data_origin"] == "published"
    hourly = pd.read_parquet(out.hourly)
    assert (hourly.battery_short_w_max_compliant >= hourly.battery_short_w_max_low_floor).all()


def test_nasa_power_sites_carry_their_origin(tmp_path):
    times = pd.date_range("2023-07-15", periods=48, freq="h", tz="UTC")
    table = pd.DataFrame({"site": "phoenix", "time_utc": times,
                          "t2m_c": 35.0 + 8.0 * np.sin(np.arange(48) / 24 * 2 * np.pi),
                          "g_sol_w_per_m2": np.clip(900.0 * np.sin(np.arange(48) / 24 * 2 * np.pi), 0, None)})
    table.to_parquet(tmp_path / "hot.parquet", index=False)
    ledger.write_json(tmp_path / "stats.json", {"data_origin": "synthetic", "labels": {"phoenix": "Phoenix"}})
    (site,) = weather.read_nasa_power_sites(tmp_path / "hot.parquet", tmp_path / "stats.json")
    assert site.origin == "synthetic" and site.hours == 48
    assert stage.source_label(site) == "nasa_power_synthetic" and "synthetic" in site.label
    ledger.write_json(tmp_path / "stats.json", {"labels": {}})
    with pytest.raises(ValueError, match="no data_origin"):
        weather.read_nasa_power_sites(tmp_path / "hot.parquet", tmp_path / "stats.json")


def test_workflow_builds_the_atlas_and_the_bands_from_all(tmp_path):
    # The rules are wired: `all` reaches them, and the mechanism figure waits for the bands.
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from paper_helpers import dry_run_rules, make_sandbox

    wd = make_sandbox(tmp_path / "wf", stages=None)
    assert {"atlas", "atlas_figure", "uncertainty", "mechanism_figure"} <= set(dry_run_rules(wd, ["all"]))
    assert "uncertainty" in dry_run_rules(wd, ["results/figures/mechanism.pdf"])
