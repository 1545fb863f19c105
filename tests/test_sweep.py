"""``marineopt sweep``: sweep files checked against the scene schema, the table's numbers,
reuse of finished points, plots and the contact sheet."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from marineopt.cli.main import main
from marineopt.sweep import SweepError, load_sweep, remote_sensing_reflectance

#: A draft scene with 8 wavelengths: the sweep's numbers do not need more here.
FAST_BASE = '[render]\nquality = "draft"\nwavelengths = 8\n'

SWEEP = '''base = "fast.toml"
images = true
width_px = 32
height_px = 18
wavelengths_nm = [443.0, 670.0]
[axes]
"wind.speed_m_s" = {winds}
"water.type" = ["I", "9C"]
'''


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("text, why", [
    ('base = "ocean"\n[axes]\n"wind.speed" = [1.0]\n',
     "'wind.speed' is not a scene field; known keys in [wind]: speed_m_s"),
    ('base = "ocean"\n[axes]\n"winds.speed_m_s" = [1.0]\n', "sections: wind, temperatures"),
    ('base = "ocean"\n[axes]\n"wind.speed_m_s" = [5.0, 41.0]\n',
     "point 1 (wind.speed_m_s = 41.0): wind.speed_m_s = 41 is outside the allowed range [0, 40]"),
    ('base = "ocean"\n[axes]\n"wind.speed_m_s" = []\n', "is not a non-empty list"),
    ('base = "ocean"\n[axes]\n"water.type" = ["IX"]\n', "water.type = 'IX' is not one of"),
    ('base = "ocean"\n', "give either [axes]"),
    ('base = "nowhere.toml"\n[axes]\n"wind.speed_m_s" = [1.0]\n', "neither a preset"),
    ('base = "ocean"\nwavelengths_nm = [300.0]\n[axes]\n"wind.speed_m_s" = [1.0]\n',
     "allowed range [380, 780] nm"),
    ('base = "ocean"\nframes = 3\n[axes]\n"wind.speed_m_s" = [1.0]\n',
     "'frames' is not a sweep key"),
])
def test_bad_sweep_files_name_the_key(tmp_path, text, why):
    p = _write(tmp_path, text)
    with pytest.raises(SweepError) as err:
        load_sweep(p)
    assert why in str(err.value) and str(p) in str(err.value)
    res = CliRunner().invoke(main, ["sweep", str(p), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and res.output.count("Error:") == 1 and why in res.output
    assert not (tmp_path / "o").exists()


def test_points_and_alternative_forms(tmp_path):
    """A [[points]] list; a turbidity point replaces the base's Jerlov type; a scene file
    base is found beside the sweep file."""
    (tmp_path / "base.toml").write_text('[wind]\nspeed_m_s = 9.0\n')
    sw = load_sweep(_write(tmp_path, 'base = "base.toml"\n[[points]]\n"water.turbidity" = 0.5\n'
                                     '[[points]]\n"water.type" = "III"\n"wind.speed_m_s" = 4.0\n'))
    assert sw.keys == ("water.turbidity", "water.type", "wind.speed_m_s")
    a, b = sw.scenes
    assert a.water.turbidity == 0.5 and a.water.type is None and a.wind.speed_m_s == 9.0
    assert b.water.type == "III" and b.wind.speed_m_s == 4.0


def test_rrs_of_a_non_scattering_deep_water_is_zero():
    """Identity: no scattering and no bottom send no light back up (eq. 6-7)."""
    from marineopt.render.scene import parse_scene

    s = parse_scene({"water": {"type": "I", "scattering": False}})
    np.testing.assert_array_equal(remote_sensing_reflectance(s, [443.0, 555.0]), 0.0)


def test_sweep_table_and_reuse(tmp_path):
    (tmp_path / "fast.toml").write_text(FAST_BASE)
    p = _write(tmp_path, SWEEP.format(winds="[4.0, 12.0]"))
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["sweep", str(p), "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["computed"] == 4 and doc["reused"] == 0
    df = pd.read_csv(out / "sweep.csv")
    assert list(df.columns) == [
        "point", "wind.speed_m_s", "water.type", "hs_m", "tp_s", "foam_coverage_fraction",
        "rrs_443nm_per_sr", "rrs_670nm_per_sr", "mean_srgb_r", "mean_srgb_g", "mean_srgb_b",
        "mean_luminance_cd_m2", "image"]
    pq = pd.read_parquet(out / "sweep.parquet")
    pd.testing.assert_frame_equal(pq, df, check_dtype=False)
    # physics the table must show: waves and foam grow with the wind, and clear oceanic
    # water (Jerlov I) is bluer than turbid coastal water (9C) (Jerlov 1976)
    calm, windy = df[df["wind.speed_m_s"] == 4.0], df[df["wind.speed_m_s"] == 12.0]
    assert (windy.hs_m.to_numpy() > calm.hs_m.to_numpy()).all()
    assert (windy.foam_coverage_fraction.to_numpy() > calm.foam_coverage_fraction.to_numpy()).all()
    clear, turbid = df[df["water.type"] == "I"], df[df["water.type"] == "9C"]
    assert (clear.rrs_443nm_per_sr.to_numpy() > turbid.rrs_443nm_per_sr.to_numpy()).all()
    assert (clear.rrs_670nm_per_sr.to_numpy() < turbid.rrs_670nm_per_sr.to_numpy()).all()
    assert np.isfinite(df.drop(columns=["water.type", "image"]).to_numpy(float)).all()
    for f in ("plots.png", "contact_sheet.png"):
        assert (out / f).stat().st_size > 0
    old = {q.name: q.stat().st_mtime_ns for q in (out / "points").iterdir()}
    # more points: only the new ones are computed, the finished ones kept as they were
    _write(tmp_path, SWEEP.format(winds="[4.0, 8.0, 12.0]"))
    res = CliRunner().invoke(main, ["sweep", str(p), "--out", str(out), "--json"])
    doc = json.loads(res.stdout)
    assert doc["computed"] == 2 and doc["reused"] == 4 and doc["points"] == 6
    for name, mtime in old.items():
        assert (out / "points" / name).stat().st_mtime_ns == mtime
    df2 = pd.read_csv(out / "sweep.csv")
    kept = df2[df2["wind.speed_m_s"] != 8.0].drop(columns="point").reset_index(drop=True)
    pd.testing.assert_frame_equal(kept, df.drop(columns="point"))
