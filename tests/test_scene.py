"""Scene files: presets, TOML round trip, range checks that name field, value and range."""

from __future__ import annotations

import math
import tomllib

import pytest

from marineopt.render.scene import (PRESETS, SceneError, load_scene, parse_scene, preset,
                                    scene_to_toml)


@pytest.mark.parametrize("name", list(PRESETS))
def test_presets_load_and_round_trip(name):
    s = preset(name)
    assert s.name == name
    again = parse_scene(tomllib.loads(scene_to_toml(s)), name=name)
    assert again == s


def test_default_preset_is_ocean_deep_water():
    s = preset()
    assert s.name == "ocean"
    assert math.isinf(s.water.depth_m)


def test_presets_differ_as_described():
    # the paper's figures: clear shallow tropical water over sand, turbid coastal water,
    # a stormy sea with foam-level wind, a deep fresh lake
    assert preset("tropical").water.depth_m < 10 and preset("tropical").water.bottom_type == "sand"
    assert preset("coastal").water.type.endswith("C")
    assert preset("storm").wind.speed_m_s > preset("ocean").wind.speed_m_s
    assert preset("crater-lake").sky.time is not None


@pytest.mark.parametrize("section,key,value,needle", [
    ("wind", "speed_m_s", 55.0, "wind.speed_m_s = 55 is outside the allowed range [0, 40]"),
    ("wind", "speed_m_s", -1.0, "[0, 40]"),
    ("water", "bottom_albedo", 1.5, "water.bottom_albedo = 1.5"),
    ("water", "depth_m", 0.0, "water.depth_m = 0 is outside the allowed range (0, inf]"),
    ("surface", "resolution", 100, "not a power of two"),
    ("camera", "fov_deg", 180.0, "camera.fov_deg = 180"),
    ("render", "width", 0, "render.width = 0 is outside the allowed range [1, 16384]"),
    ("render", "quality", "best", "render.quality = 'best' is not one of draft, balanced, reference"),
    ("sky", "atmospheric_turbidity", 0.5, "sky.atmospheric_turbidity = 0.5"),
    ("wind", "speed_m_s", "fast", "wind.speed_m_s = 'fast' is not a number"),
])
def test_out_of_range_names_field_value_range(section, key, value, needle):
    with pytest.raises(SceneError) as exc:
        parse_scene({section: {key: value}})
    assert needle in str(exc.value)


def test_unknown_key_and_section_are_errors():
    with pytest.raises(SceneError, match=r"wind.sped_m_s is not a known key"):
        parse_scene({"wind": {"sped_m_s": 3.0}})
    with pytest.raises(SceneError, match=r"\[winds\] is not a scene section"):
        parse_scene({"winds": {}})
    with pytest.raises(SceneError, match=r"render.effects.glitter is not an effect"):
        parse_scene({"render": {"effects": {"glitter": "on"}}})


def test_depth_inf_string_and_literal():
    assert math.isinf(parse_scene({"water": {"depth_m": "inf"}}).water.depth_m)
    assert math.isinf(parse_scene(tomllib.loads("[water]\ndepth_m = inf\n")).water.depth_m)


def test_water_type_or_turbidity_exclusive():
    assert parse_scene({"water": {"turbidity": 0.5}}).water.type is None
    with pytest.raises(SceneError, match="exactly one of water.type"):
        parse_scene({"water": {"turbidity": 0.5, "type": "II"}})
    with pytest.raises(SceneError, match="water.type = 'XII'"):
        parse_scene({"water": {"type": "XII"}})


def test_underwater_camera_refused_clearly():
    with pytest.raises(SceneError, match="underwater camera is not supported"):
        parse_scene({"camera": {"height_m": -2.0}})
    with pytest.raises(SceneError, match="underwater camera is not supported"):
        parse_scene({"camera": {"position_m": [0.0, 0.0, 0.0]}})


def test_camera_look_at_alternative():
    s = parse_scene({"camera": {"position_m": [1.0, 2.0, 5.0], "look_at_m": [1.0, 50.0, 0.0]}})
    assert s.camera.position == (1.0, 2.0, 5.0)
    assert s.camera.yaw_deg is None
    with pytest.raises(SceneError, match="equals the camera position"):
        parse_scene({"camera": {"position_m": [0, 0, 5.0], "look_at_m": [0, 0, 5.0]}})


def test_effect_overrides_accept_bool_and_words():
    s = parse_scene({"render": {"effects": {"foam": True, "glint": "off", "bottom": "auto"}}})
    assert s.render.effects == {"foam": "on", "glint": "off"}


def test_sun_from_time_and_place():
    # Crater Lake (42.94 N) at local solar noon in mid July: the sun's elevation is
    # 90 - latitude + declination; declination on 15 July is about +21.5 deg
    # (Spencer 1971 / any almanac), so about 68.5 deg; the SPA value must be within 3 deg
    # (20:00 UTC is ~10 min from solar noon at 122.1 W, with the equation of time).
    el, az = preset("crater-lake").sky.sun_angles_deg()
    assert abs(el - 68.5) < 3.0
    assert 150.0 < az < 230.0
    with pytest.raises(SceneError, match="no UTC offset"):
        parse_scene({"sky": {"time": "2000-07-15T20:00:00", "latitude_deg": 0.0,
                             "longitude_deg": 0.0}})


# ------------------------------------------------------------ sun below the horizon (issue 12)
@pytest.mark.parametrize("elevation_deg", [-1.0, -60.0])
def test_preetham_sun_below_horizon_is_refused(elevation_deg):
    # The renderer used to light a night with the horizon sun's daylight (the same
    # 10,600 lx on the sea at -1 and -60 deg). The Preetham sky is defined only for a
    # sun zenith in [0, 90] deg (Preetham et al. 1999; PreethamSky refuses more), so
    # the scene is refused, naming the field, the value and the allowed range.
    with pytest.raises(SceneError) as exc:
        parse_scene({"sky": {"sun_elevation_deg": elevation_deg, "sun_azimuth_deg": 180.0}})
    msg = str(exc.value)
    assert f"sky.sun_elevation_deg = {elevation_deg:g} " in msg
    assert "[0, 90] deg" in msg and "preetham" in msg


def test_preetham_sun_at_horizon_and_constant_sky_below_are_allowed():
    assert parse_scene({"sky": {"sun_elevation_deg": 0.0}}).sky.sun_angles_deg()[0] == 0.0
    s = parse_scene({"sky": {"model": "constant", "luminance_cd_m2": 100.0,
                             "sun_elevation_deg": -60.0, "sun_azimuth_deg": 0.0}})
    assert s.sky.sun_angles_deg() == (-60.0, 0.0)


def test_preetham_sun_from_time_below_horizon_names_time_and_elevation():
    # Local midnight at 50 N, 0 E on the June solstice: the sun's elevation is
    # latitude + declination - 90 = 50 + 23.44 - 90 = -16.56 deg (declination from any
    # almanac; the equation of time, -1.8 min, moves it by < 0.1 deg).
    from marineopt.sky.sun import sun_position

    t = "2026-06-21T00:00:00+00:00"
    elev = float(sun_position(t, 50.0, 0.0).elevation_deg)
    assert abs(elev - (-16.56)) < 0.3
    with pytest.raises(SceneError) as exc:
        parse_scene({"sky": {"time": t, "latitude_deg": 50.0, "longitude_deg": 0.0}})
    msg = str(exc.value)
    assert f"sky.time = {t}" in msg and f"elevation {elev:.2f} deg" in msg
    assert "[0, 90] deg" in msg


def test_load_scene_file(tmp_path):
    p = tmp_path / "calm.toml"
    p.write_text('[wind]\nspeed_m_s = 0.0\n[water]\nturbidity = 1.0\n', encoding="utf-8")
    s = load_scene(p)
    assert s.name == "calm" and s.wind.speed_m_s == 0.0 and s.water.turbidity == 1.0
    bad = tmp_path / "bad.toml"
    bad.write_text("[wind\n", encoding="utf-8")
    with pytest.raises(SceneError, match="not valid TOML"):
        load_scene(bad)
    with pytest.raises(FileNotFoundError):
        load_scene(tmp_path / "missing.toml")


# --------------------------------------------------------------------- constant sky, water
def test_constant_sky_has_no_sun_unless_given_and_round_trips():
    s = parse_scene({"sky": {"model": "constant", "luminance_cd_m2": 2000.0}})
    assert s.sky.model == "constant" and not s.sky.has_sun
    with pytest.raises(ValueError, match="no sun"):
        s.sky.sun_angles_deg()
    assert parse_scene(tomllib.loads(scene_to_toml(s)), name=s.name) == s
    with_sun = parse_scene({"sky": {"model": "constant", "luminance_cd_m2": 2000.0,
                                    "sun_elevation_deg": 40.0, "sun_azimuth_deg": 90.0}})
    assert with_sun.sky.has_sun and with_sun.sky.sun_angles_deg() == (40.0, 90.0)
    assert parse_scene(tomllib.loads(scene_to_toml(with_sun)), name="scene") == with_sun
    # the default sky is Preetham's, with its sun
    assert preset("ocean").sky.model == "preetham" and preset("ocean").sky.has_sun


@pytest.mark.parametrize("sky,needle", [
    ({"model": "uniform"}, "sky.model = 'uniform' is not one of preetham, constant"),
    ({"model": "constant"}, "sky.luminance_cd_m2 is required"),
    ({"model": "constant", "luminance_cd_m2": 0.0},
     "sky.luminance_cd_m2 = 0 is outside the allowed range (0, 100000]"),
    ({"model": "constant", "luminance_cd_m2": 2e5}, "(0, 100000]"),
    ({"model": "constant", "luminance_cd_m2": "bright"}, "sky.luminance_cd_m2 = 'bright' is not"),
    ({"luminance_cd_m2": 1000.0}, "only allowed with sky.model = \"constant\""),
])
def test_constant_sky_fields_checked(sky, needle):
    with pytest.raises(SceneError) as exc:
        parse_scene({"sky": sky})
    assert needle in str(exc.value)


def test_water_scattering_switch():
    s = parse_scene({"water": {"scattering": False}})
    assert s.water.scattering is False
    assert parse_scene(tomllib.loads(scene_to_toml(s))) == s
    assert preset("ocean").water.scattering is True
    with pytest.raises(SceneError, match=r"water.scattering = 'no' is not true or false"):
        parse_scene({"water": {"scattering": "no"}})
