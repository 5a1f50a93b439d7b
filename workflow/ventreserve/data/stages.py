"""Snakemake entry points of the data stage (one function per rule in workflow/rules/data.smk).

Each takes ``(params, input, output, log_path)``; ``params`` carries ``data`` (the config
section), ``data_source`` and ``seed``. Paths are relative to the workflow root.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from .. import ledger
from ..logs import stage_logger
from . import fetch
from .archive import verify_zip
from . import kuleuven as kul
from . import nasa_power as npw
from . import samples

STAGE = "data"


def _battery_module(name: str):
    """The battery stage's sample generator + parser module (issue 4), imported lazily."""
    import importlib

    try:
        return importlib.import_module(f"ventreserve.data.{name}")
    except ImportError as exc:
        raise RuntimeError(f"ventreserve.data.{name} (sample generator and parser, written by the battery "
                           f"stage, issue 4) cannot be imported: {exc}") from exc


# --------------------------------------------------------------------------------------------
# fetch + manifest
# --------------------------------------------------------------------------------------------
def run_manifest(params, input, output, log_path, dataset: str):
    with stage_logger(f"manifest_{dataset}", log_path) as log:
        manifest = fetch.write_manifest(input.record, output.manifest, log)
        log.info("%s manifest: %d file(s), data_origin=%s; %s", dataset, len(manifest["files"]),
                 manifest["data_origin"], manifest["note"])


def hot_site_points(nasa_cfg: dict) -> list[dict]:
    return [{"name": s["name"], "latitude": s["latitude"], "longitude": s["longitude"], "start": s["start"],
             "end": s["end"], "climate": s["sample"]} for s in nasa_cfg["sites"]]


def run_fetch_nasa_power(params, input, output, log_path):
    with stage_logger("fetch_nasa_power", log_path) as log:
        data = params["data"]
        record = fetch.fetch_power_points(hot_site_points(data["nasa_power"]), Path(output.record).parent,
                                          data["nasa_power"], data["http"], params["data_source"], params["seed"],
                                          "nasa_power", log)
        fetch.write_record(record, output.record)


def run_fetch_kuleuven(params, input, output, log_path):
    with stage_logger("fetch_kuleuven", log_path) as log:
        data = params["data"]
        cfg = data["kuleuven"]
        raw_dir = Path(output.record).parent

        reports = {}

        def validate(path):
            # Every member once (CRC of skipped members too), then the sessions; both streamed.
            verify_zip(path, cfg["max_members"], cfg["max_unpacked_bytes"], cfg["max_compression_ratio"])
            _, reports[str(path)] = kul.read_archive(path, **kul.reader_options(cfg))

        def make_sample(sample_dir):
            return [samples.kuleuven_zip(Path(sample_dir) / cfg["sample"]["file_name"], cfg["sample"], cfg["modes"],
                                         cfg["sample"]["climate"], params["seed"])]

        record = fetch.fetch_repository(
            "kuleuven", raw_dir, client=fetch.dataverse_client(cfg), wanted=cfg["files"], suffixes={".zip"},
            validate=validate, make_sample=make_sample, mode=params["data_source"],
            landing=f"https://doi.org/{cfg['doi']} (KU Leuven RDR)", http_cfg=data["http"], log=log)
        if record["data_origin"] == "synthetic":
            for f in record["files"]:
                validate(f["path"])
        record["extra"] = {"archive_report": {Path(f["path"]).name: reports[f["path"]] for f in record["files"]
                                              if f["path"] in reports}}
        for name, rep in record["extra"]["archive_report"].items():
            log.info("%s: %d session file(s) %s; %d other member(s) skipped %s; files lacking a signal %s; "
                     "masked values %s", name, rep["session_files"], rep["sessions_per_mode"], rep["skipped_members"],
                     rep["skipped_by_kind"], rep["files_lacking_signal"], rep["masked_values"])
        fetch.write_record(record, output.record)


def _fetch_battery_dataset(params, output, log_path, dataset: str, client, suffixes, landing: str):
    """GOTION / P42A: the battery stage's parser validates, its generator writes the sample."""
    with stage_logger(f"fetch_{dataset}", log_path) as log:
        module = _battery_module(dataset)
        validate = module.read_gotion if dataset == "gotion" else module.read_arbin
        cfg = params["data"][dataset]
        record = fetch.fetch_repository(
            dataset, Path(output.record).parent, client=client(cfg), wanted=cfg["files"], suffixes=suffixes,
            validate=validate, make_sample=lambda d: module.write_sample(Path(d), params["seed"]),
            mode=params["data_source"], landing=landing, http_cfg=params["data"]["http"], log=log,
            include=cfg.get("include", ()), exclude=cfg.get("exclude", ()))
        fetch.write_record(record, output.record)


def run_fetch_gotion(params, input, output, log_path):
    cfg = params["data"]["gotion"]
    _fetch_battery_dataset(params, output, log_path, "gotion", fetch.mendeley_client, {".xlsx"},
                           f"https://data.mendeley.com/datasets/{cfg['dataset_id']}/{cfg['version']}")


def run_fetch_p42a(params, input, output, log_path):
    cfg = params["data"]["p42a"]
    _fetch_battery_dataset(params, output, log_path, "p42a", fetch.osf_client, set(cfg["suffixes"]),
                           f"https://osf.io/{cfg['node']}/ (OSF storage)")


# --------------------------------------------------------------------------------------------
# NASA POWER hot sites
# --------------------------------------------------------------------------------------------
def run_nasa_hot_sites(params, input, output, log_path):
    with stage_logger("nasa_hot_sites", log_path) as log:
        cfg = params["data"]["nasa_power"]
        manifest = fetch.read_manifest(input.manifest)
        by_name = {Path(f["path"]).name: f for f in manifest["files"]}
        responses, fills = {}, {}
        for site in cfg["sites"]:
            name = fetch.power_file_name(site["name"], site["start"], site["end"], cfg["format"])
            if name not in by_name:
                raise FileNotFoundError(f"{input.manifest} lists no {name} for site {site['name']}")
            resp = npw.parse_power_file(by_name[name]["path"], fmt=cfg["format"], required=cfg["parameters"])
            want = samples.hourly_index(site["start"], site["end"])
            resp.data = resp.data.reindex(want)
            resp.data.index.name = "time_utc"
            responses[site["name"]] = resp
            fills[site["name"]] = resp.fill_counts
            log.info("%s: %d h, fill counts %s, units %s", site["name"], resp.n_hours, resp.fill_counts, resp.units)
        table = npw.hot_site_table(responses)
        stats = npw.hot_site_stats(table, cfg["t_threshold_c"], cfg["g_threshold_w_per_m2"], fills)
        stats["data_origin"] = manifest["data_origin"]
        stats["note"] = manifest["note"]
        stats["labels"] = {s["name"]: s["label"] for s in cfg["sites"]}
        ledger.write_table_parquet(output.table, table, manifest["data_origin"])
        ledger.write_json(output.stats, stats)
        tot = stats["total"]
        numbers = [
            ("nasa.samples_total", tot["samples"], "h", "hourly samples over all sites"),
            ("nasa.hours_ge_40c_total", tot["hours_ge_t"], "h", f"T2M >= {cfg['t_threshold_c']} C"),
            ("nasa.hours_ge_40c_ge_700wm2_total", tot["hours_ge_t_ge_g"], "h",
             f"T2M >= {cfg['t_threshold_c']} C and ALLSKY_SFC_SW_DWN >= {cfg['g_threshold_w_per_m2']} W/m2"),
            ("nasa.t2m_peak_c", tot["t2m_peak_c"], "degC", f"at {tot['peak_site']}"),
            ("nasa.g_sol_max_w_per_m2", tot["g_sol_max_w_per_m2"], "W/m2"),
            ("nasa.missing_t2m_total", tot["missing_t2m"], "h", "fill (-999) hours of T2M"),
            ("nasa.n_sites", len(stats["sites"]), "1"),
            ("nasa.threshold_t2m_c", float(cfg["t_threshold_c"]), "degC", "hot-hour threshold (config)"),
            ("nasa.threshold_g_sol_w_per_m2", float(cfg["g_threshold_w_per_m2"]), "W/m2",
             "joint solar threshold (config)"),
        ]
        for site, s in stats["sites"].items():
            numbers += [(f"nasa.{site}.hours_ge_40c", s["hours_ge_t"], "h"),
                        (f"nasa.{site}.hours_ge_40c_ge_700wm2", s["hours_ge_t_ge_g"], "h"),
                        (f"nasa.{site}.t2m_peak_c", s["t2m_peak_c"], "degC", f"at {s['t2m_peak_time_utc']}"),
                        (f"nasa.{site}.samples", s["samples"], "h")]
        records = ledger.make_records(STAGE, "nasa_hot_sites", numbers, inputs=[input.manifest] +
                                      [f["path"] for f in manifest["files"]],
                                      params={k: cfg[k] for k in ("t_threshold_c", "g_threshold_w_per_m2", "sites")},
                                      data_origin=manifest["data_origin"])
        ledger.write_stage_numbers(output.numbers, records)
        log.info("hot sites (%s): %d samples, %d h >= %.0f C, %d h jointly >= %.0f W/m2, peak %.2f C at %s",
                 manifest["data_origin"], tot["samples"], tot["hours_ge_t"], cfg["t_threshold_c"],
                 tot["hours_ge_t_ge_g"], cfg["g_threshold_w_per_m2"], tot["t2m_peak_c"], tot["peak_site"])


# --------------------------------------------------------------------------------------------
# KU Leuven x NASA POWER merge
# --------------------------------------------------------------------------------------------
def _zip_files(manifest) -> list[Path]:
    zips = [Path(f["path"]) for f in manifest["files"] if f["path"].lower().endswith(".zip")]
    if not zips:
        raise FileNotFoundError(f"KU Leuven manifest lists no .zip file: {manifest['files']}")
    return zips


def run_prepare_kuleuven(params, input, output, log_path):
    """Parse the session CSVs, resample to 60 s, assign grid cells, list the grid requests."""
    with stage_logger("prepare_kuleuven", log_path) as log:
        cfg = params["data"]["kuleuven"]
        manifest = fetch.read_manifest(input.manifest)
        sessions, reports = {}, {}
        for z in _zip_files(manifest):
            found, reports[z.name] = kul.read_archive(z, **kul.reader_options(cfg))
            log.info("%s: %d session CSVs, %d other member(s) skipped", z, len(found), reports[z.name]["skipped_members"])
            clash = set(found) & set(sessions)
            if clash:
                raise kul.KuLeuvenSchemaError(f"{z}: session(s) {sorted(clash)[:3]} also in another zip")
            sessions.update(found)
        table = kul.resample_sessions(sessions, cfg["resample_s"])
        requests_ = kul.grid_requests(table)
        ledger.write_table_parquet(output.table, table, manifest["data_origin"])
        ledger.write_json(output.requests, {"data_origin": manifest["data_origin"], "grid_points": requests_,
                                            "resample_s": cfg["resample_s"], "archive_report": reports})
        log.info("%d sessions -> %d rows at %s s; %d grid points", len(sessions), len(table), cfg["resample_s"],
                 len(requests_))


def run_fetch_kuleuven_weather(params, input, output, log_path):
    with stage_logger("fetch_kuleuven_weather", log_path) as log:
        data = params["data"]
        req = json.loads(Path(input.requests).read_text())
        climate = data["kuleuven"]["sample"]["climate"]
        points = [{"name": g["grid_point"], "latitude": g["latitude"], "longitude": g["longitude"],
                   "start": g["start"], "end": g["end"], "climate": climate} for g in req["grid_points"]]
        record = fetch.fetch_power_points(points, Path(output.record).parent, data["nasa_power"], data["http"],
                                          params["data_source"], params["seed"], "nasa_power_grid", log)
        fell_back = params["data_source"] != "sample" and record["data_origin"] == "synthetic"
        record["extra"] = {"grid_points": len(points), "download_failures": len(points) if fell_back else 0}
        fetch.write_record(record, output.record)


def _download_failures_note(failures: int, grid_points: int, wx_manifest: dict) -> str:
    """What a failure count means: the grid points whose weather was not downloaded. In ``auto``
    mode the first unreachable request ends the attempt (fetch.fetch_power_points), so the count
    is of grid points left without real weather, not of requests sent; the reason is the weather
    manifest's."""
    if not failures:
        return ""
    why = str(wx_manifest.get("note", "")).removeprefix("fell back to the embedded synthetic sample because: ")
    return (f"{failures} of {grid_points} grid points got no downloaded weather and took the embedded sample's: "
            f"{why[:160]}{'...' if len(why) > 160 else ''}")


def run_merge_kuleuven(params, input, output, log_path):
    with stage_logger("merge_kuleuven", log_path) as log:
        cfg = params["data"]["kuleuven"]
        nasa_cfg = params["data"]["nasa_power"]
        tel_manifest = fetch.read_manifest(input.kuleuven_manifest)
        wx_manifest = fetch.read_manifest(input.weather_manifest)
        table = pd.read_parquet(input.table)
        req = json.loads(Path(input.requests).read_text())
        by_name = {Path(f["path"]).name: f["path"] for f in wx_manifest["files"]}
        weather = {}
        for g in req["grid_points"]:
            name = fetch.power_file_name(g["grid_point"], g["start"], g["end"], nasa_cfg["format"])
            if name not in by_name:
                raise FileNotFoundError(f"{input.weather_manifest} lists no {name} for grid point {g['grid_point']}")
            weather[g["grid_point"]] = npw.parse_power_file(by_name[name], fmt=nasa_cfg["format"],
                                                            required=kul.WEATHER_VARIABLES)
        merged = kul.join_weather(table, weather)
        extra = wx_manifest.get("extra") or {}
        stats = kul.merge_stats(merged, cfg["modes"], len(req["grid_points"]), extra.get("download_failures", 0))
        origin = ledger.combine_origins(tel_manifest["data_origin"], wx_manifest["data_origin"])
        ledger.write_table_parquet(output.merged, merged, origin)
        manifest = {"name": "KU Leuven BEV + NASA POWER weather-coupled dataset (ventreserve rebuild)",
                    "data_origin": origin, "telemetry_origin": tel_manifest["data_origin"],
                    "weather_origin": wx_manifest["data_origin"], "resample_s": cfg["resample_s"],
                    "weather_variables": kul.WEATHER_VARIABLES, **stats,
                    "archive_report": req.get("archive_report", {}),
                    "inputs": {"telemetry_manifest": input.kuleuven_manifest,
                               "weather_manifest": input.weather_manifest},
                    "note": f"telemetry: {tel_manifest['note']} | weather: {wx_manifest['note']}"}
        ledger.write_json(output.manifest, manifest)
        numbers = [
            ("kuleuven.rows", stats["rows"], "rows", f"{cfg['resample_s']} s rows"),
            ("kuleuven.resolution_s", int(cfg["resample_s"]), "s", "resampling step (config)"),
            ("kuleuven.sessions", stats["sessions"], "sessions"),
            ("kuleuven.modes", stats["modes"], "modes"),
            ("kuleuven.grid_points", stats["grid_points"], "points"),
            ("kuleuven.download_failures", stats["download_failures"], "requests", _download_failures_note(
                stats["download_failures"], stats["grid_points"], wx_manifest)),
            ("kuleuven.coverage_min", stats["coverage_min"], "fraction",
             "minimum over " + ", ".join(kul.WEATHER_VARIABLES)),
            ("kuleuven.unresolved_rows", stats["unresolved_rows"], "rows"),
            ("kuleuven.ambient_t2m_correlation", stats["ambient_t2m_correlation"], "1",
             "Pearson r, VCFRONT_tempAmbient vs NASA POWER T2M"),
            ("kuleuven.t_b_p95_c", stats["t_b_p95_c"], "degC", "95th percentile of BMSmaxPackTemperature"),
        ]
        numbers += [(f"kuleuven.sessions_{m}", n, "sessions") for m, n in stats["sessions_per_mode"].items()]
        numbers += [(f"kuleuven.coverage_{v.lower()}", c, "fraction") for v, c in stats["coverage"].items()]
        records = ledger.make_records(STAGE, "merge_kuleuven", numbers,
                                      inputs=[input.kuleuven_manifest, input.weather_manifest],
                                      params={"resample_s": cfg["resample_s"], "modes": cfg["modes"]},
                                      data_origin=origin)
        ledger.write_stage_numbers(output.numbers, records)
        log.info("merge (%s): %s", origin, {k: stats[k] for k in ("rows", "sessions", "modes", "grid_points",
                                                                  "coverage_min", "unresolved_rows",
                                                                  "ambient_t2m_correlation", "t_b_p95_c")})
