"""KU Leuven: safe zip handling, session CSV schema, 60 s resampling, grid assignment, merge."""

from __future__ import annotations

import io
import zipfile

import numpy as np
import pandas as pd
import pytest

from ventreserve.data import archive, kuleuven as kul, nasa_power as npw, samples

# Mode key -> the real folder name of the KU Leuven archive (config data.kuleuven.modes).
MODES = {"driving": "driving sessions", "charging_ac": "slow charging sessions",
         "charging_dc": "fast charging sessions", "parked": "parking sessions"}
GPS = {"latitude": ["GPSLatitude04F", "Latitude"], "longitude": ["GPSLongitude04F", "Longitude"]}
SAMPLE = {"file_name": "s.zip", "root": "BEV energy dynamic data_V2", "vehicles": ["BEV1", "BEV2"],
          "sessions_per_mode": 2, "first_day": "2023-07-01", "days": 5,
          "row_period_s": 5.0, "home_lat": 50.88, "home_lon": 4.70, "roam_deg": 0.4}
CLIMATE = {"t2m_mean_c": 21.0, "t2m_amplitude_c": 5.5, "cloudiness": 1.0}


def _zip(path, members: dict):
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return path


def test_zip_with_parent_path_member_is_refused_and_nothing_extracted(tmp_path):
    z = _zip(tmp_path / "evil.zip", {"BEV_V2/driving/ok.csv": "a", "../../escape.txt": "x"})
    with pytest.raises(archive.UnsafeArchiveError, match=r"'\.\./\.\./escape.txt' points outside"):
        archive.safe_extract(z, tmp_path / "out")
    assert not (tmp_path / "out").exists() and not (tmp_path.parent / "escape.txt").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["evil.zip"]
    with pytest.raises(archive.UnsafeArchiveError):
        kul.read_sessions(z, MODES, 100, 10**6)


def test_zip_over_the_size_and_member_caps(tmp_path):
    z = _zip(tmp_path / "big.zip", {"a/driving/1.csv": "0" * 2000, "a/driving/2.csv": "0" * 2000})
    with pytest.raises(archive.UnsafeArchiveError, match="exceeds the cap of 3000 bytes"):
        archive.safe_extract(z, tmp_path / "out", max_unpacked_bytes=3000)
    with pytest.raises(archive.UnsafeArchiveError, match="2 members, more than the cap of 1"):
        archive.safe_extract(z, tmp_path / "out", max_members=1)
    assert not (tmp_path / "out").exists()
    files = archive.safe_extract(z, tmp_path / "out")
    assert sorted(p.name for p in files) == ["1.csv", "2.csv"] and all(p.stat().st_size == 2000 for p in files)


def test_real_layout_nested_zip_other_members_skipped_and_missing_signals_tolerated(tmp_path):
    """The real archive: mode folders by their real names under one top-level folder, in a
    zip nested in the zip, next to totalenergy_2years/, 000001.mf4/.csv, CAN.dbc and scripts;
    BEVn_ file names; a charging file without DI_uiSpeed; SNA codes; GPS as CAN signals."""
    drive = ("Timestamp,RawBattCurrent132,BattVoltage132,BMSmaxPackTemperature,VCFRONT_tempAmbient,DI_uiSpeed,"
             "GPSLatitude04F,GPSLongitude04F\n"
             "2023-07-01T10:00:00Z,50,350,30,SNA,60,50.88,4.70\n"
             "2023-07-01T10:00:01Z,,351,30.5,21,61,0,0\n")
    charge = ("Timestamp,RawBattCurrent132,BattVoltage132,BMSmaxPackTemperature,ChargeLinePower264\n"
              "2023-07-02T20:00:00Z,-30,360,25,11\n")
    inner = io.BytesIO()
    with zipfile.ZipFile(inner, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in {"BEV data/driving sessions/BEV1_drive1.csv": drive,
                           "BEV data/slow charging sessions/2023-07/BEV2_2023-07-02-night.csv": charge,
                           "BEV data/fast charging sessions/BEV1_DC1.csv": charge,
                           "BEV data/parking sessions/BEV2_park1.csv": charge,
                           "BEV data/totalenergy_2years/module1.csv": "Timestamp,X\n1,2\n",
                           "BEV data/000001.mf4": b"MDF", "BEV data/000001.csv": "Timestamp,X\n1,2\n",
                           "BEV data/CAN.dbc": "VERSION", "BEV data/data_processing/run.py": "#"}.items():
            zf.writestr(name, data)
    z = _zip(tmp_path / "BEV energy dynamic data_V2.zip", {"BEV energy dynamic data_V2/inner.zip": inner.getvalue()})
    sessions, rep = kul.read_archive(z, MODES, 100, 10**6, gps_columns=GPS, no_value_codes=["SNA"], max_ratio=200)
    assert sorted(sessions) == [("charging_ac", "2023-07/BEV2_2023-07-02-night"), ("charging_dc", "BEV1_DC1"),
                                ("driving", "BEV1_drive1"), ("parked", "BEV2_park1")]
    assert rep["nested_zips"] == 1 and rep["session_files"] == 4 and rep["skipped_members"] == 5
    assert rep["skipped_by_kind"] == {"totalenergy_2years": 1, ".mf4": 1, ".csv outside the session folders": 1,
                                      ".dbc": 1, ".py": 1}
    assert rep["vehicles"] == {"BEV1": 2, "BEV2": 2}
    assert rep["files_lacking_signal"]["DI_uiSpeed"] == 3 and rep["files_lacking_signal"]["GPS latitude"] == 3
    assert rep["masked_values"] == {"VCFRONT_tempAmbient": 1, "gps_zero_fix": 1}
    d = sessions[("driving", "BEV1_drive1")]
    assert np.isnan(d.t_amb_vehicle_c.iloc[0]) and d.t_amb_vehicle_c.iloc[1] == 21
    assert d.latitude_deg.iloc[0] == 50.88 and np.isnan(d.latitude_deg.iloc[1]) and np.isnan(d.pack_current_a.iloc[1])
    assert sessions[("parked", "BEV2_park1")].speed_kph.isna().all()
    table = kul.resample_sessions(sessions, 60)
    assert set(table.vehicle) == {"BEV1", "BEV2"}


def test_only_timestamp_is_required_and_errors_name_the_member(tmp_path):
    z = _zip(tmp_path / "k.zip", {"top/parking sessions/BEV1_p.csv": "Time,RawBattCurrent132\n1,2\n"})
    with pytest.raises(kul.KuLeuvenSchemaError, match=r"k.zip:top/parking sessions/BEV1_p.csv: missing column "
                                                      r"Timestamp"):
        kul.read_sessions(z, MODES, 100, 10**6)
    z2 = _zip(tmp_path / "m.zip", {"top/towing/s.csv": "Timestamp\n1\n", "top/CAN.dbc": "x"})
    with pytest.raises(kul.KuLeuvenSchemaError, match=r"no session CSVs in the folders .*2 other member\(s\) skipped"):
        kul.read_sessions(z2, MODES, 100, 10**6)


def test_zip_bomb_ratio_and_html_page_are_refused(tmp_path):
    z = tmp_path / "bomb.zip"
    with zipfile.ZipFile(z, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("a/driving sessions/BEV1_x.csv", b"0" * (8 << 20))  # 8 MiB of zeros deflate ~1000x
    with pytest.raises(archive.UnsafeArchiveError, match="zip bomb"):
        kul.read_archive(z, MODES, 100, 10**9, max_ratio=200)
    html = tmp_path / "page.zip"
    html.write_text("<!DOCTYPE html><html><body>Sign in</body></html>")
    with pytest.raises(archive.BadArchiveError, match="an HTML page"):
        kul.read_archive(html, MODES, 100, 10**9)


def test_bad_crc_is_a_bad_archive_error(tmp_path):
    z = _zip(tmp_path / "c.zip", {"a/driving sessions/BEV1_x.csv": "Timestamp,DI_uiSpeed\n" + "2023-07-01,1\n" * 50})
    data = bytearray(z.read_bytes())
    at = data.index(b"2023-07-01,1")  # stored member: flip one payload byte, the CRC no longer matches
    data[at] = ord("3")
    z.write_bytes(bytes(data))
    with pytest.raises(archive.BadArchiveError, match="corrupt"):
        archive.verify_zip(z, 100, 10**6)
    with pytest.raises(archive.BadArchiveError):
        kul.read_archive(z, MODES, 100, 10**6)


def test_timestamps_epoch_and_iso_agree():
    iso = kul.parse_timestamps(pd.Series(["2023-07-01T10:00:00Z", "2023-07-01T10:00:05Z"]), "x")
    naive = kul.parse_timestamps(pd.Series(["2023-07-01 10:00:00", "2023-07-01 10:00:05"]), "x")
    epoch_ms = kul.parse_timestamps(pd.Series([1688205600000, 1688205605000]), "x")
    assert (iso == naive).all() and (iso == epoch_ms).all()


@pytest.fixture(scope="module")
def sample_table(tmp_path_factory):
    z = samples.kuleuven_zip(tmp_path_factory.mktemp("k") / "s.zip", SAMPLE, MODES, CLIMATE, seed=3)
    sessions, report = kul.read_archive(z, MODES, 1000, 10**8, gps_columns=GPS, no_value_codes=["SNA"])
    # The sample has the real archive's extra members and missing signals.
    assert report["skipped_members"] == 6 and report["files_lacking_signal"]["DI_uiSpeed"] == 6
    assert report["masked_values"]["VCFRONT_tempAmbient"] > 0 and set(report["vehicles"]) == {"BEV1", "BEV2"}
    return sessions, kul.resample_sessions(sessions, 60)


def test_sample_sessions_resample_to_60s_and_get_grid_cells(sample_table):
    sessions, table = sample_table
    assert len(sessions) == 8 and {m for m, _ in sessions} == set(MODES)
    for (mode, sid), grp in table.groupby(["mode", "session"]):
        raw = sessions[(mode, sid)]
        assert (grp.time_utc.diff().dropna() >= pd.Timedelta(seconds=60)).all()
        assert (grp.time_utc.dt.second == 0).all()
        # Bin means stay inside the raw range, and the count of bins matches the span.
        assert grp.t_b_max_c.max() <= raw.t_b_max_c.max() + 1e-9
        span_bins = int((raw.index.max().floor("60s") - raw.index.min().floor("60s")).total_seconds() // 60) + 1
        assert len(grp) == span_bins
    assert table.grid_point.notna().all()
    la, lo = npw.grid_cell(table.latitude_deg, table.longitude_deg)
    assert np.allclose(la, table.grid_lat_deg) and np.allclose(lo, table.grid_lon_deg)


def test_merge_with_weather_of_the_same_field(sample_table):
    sessions, table = sample_table
    reqs = kul.grid_requests(table)
    assert len({r["grid_point"] for r in reqs}) == len(reqs) == table.grid_point.nunique()
    weather = {r["grid_point"]: npw.parse_power_json(
        samples.power_json(r["latitude"], r["longitude"], r["start"], r["end"], CLIMATE, 3)) for r in reqs}
    merged = kul.join_weather(table, weather)
    stats = kul.merge_stats(merged, MODES, len(reqs), 0)
    assert stats["rows"] == len(table) and stats["sessions"] == 8 and stats["modes"] == 4
    assert stats["coverage_min"] == 1.0 and stats["unresolved_rows"] == 0
    assert 0.6 < stats["ambient_t2m_correlation"] < 0.999
    assert stats["t_b_p95_c"] == pytest.approx(np.nanpercentile(table.t_b_max_c, 95))
    # Drop one grid point's weather: its rows become unresolved and coverage falls accordingly.
    gone = reqs[0]["grid_point"]
    partial = kul.merge_stats(kul.join_weather(table, {k: v for k, v in weather.items() if k != gone}), MODES,
                              len(reqs), 1)
    n_gone = int((table.grid_point == gone).sum())
    assert partial["unresolved_rows"] == n_gone
    assert partial["coverage"]["T2M"] == pytest.approx(1 - n_gone / len(table))


def test_download_failures_say_grid_points_left_without_real_weather_and_why():
    # auto mode stops at the first unreachable request, so the count is of grid points without
    # downloaded weather, and the note says so with the weather manifest's reason
    from ventreserve.data.stages import _download_failures_note

    manifest = {"note": "fell back to the embedded synthetic sample because: https://power.example: source not "
                        "reachable (ConnectionError: " + "x" * 300 + ")"}
    note = _download_failures_note(7, 7, manifest)
    assert note.startswith("7 of 7 grid points got no downloaded weather and took the embedded sample's: "
                           "https://power.example: source not reachable")
    assert note.endswith("...") and len(note) < 300
    assert _download_failures_note(0, 39, {"note": "real"}) == ""
