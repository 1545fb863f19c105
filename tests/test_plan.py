"""Effect planning: decisions and reasons, forcing, and the honesty test.

Honesty: for every effect the planner skips, in the presets and in purpose-made
scenes, forcing it on changes the image by less than CIE Delta E 2000 = 1 at the
99th percentile of pixels (colour-science's ``delta_E(..., method="CIE 2000")``).
Both images use the same exposure (the skipped one's), so only the effect differs.

At 48 x 32 a pixel covers several waves; at realistic sizes the resolved facets
reflect some rays at grazing, where Smith's occlusion acts, and sub-pixel detail
changes: the presets are also checked at 240 x 135, the smallest 16:9 size at which
the planner's old mean-plane estimate of reflection occlusion failed (coastal:
p99 Delta E 1.49; 0.69 at 160 x 90), the coastal preset at its own 960 x 540
(p99 1.44 with the old estimate) and the close, steep view at 960 x 540 (1.36).
"""

from __future__ import annotations

import colour
import numpy as np
import pytest

from marineopt.render.plan import QUALITY_SETTINGS, plan_scene, visible_pixel_threshold
from marineopt.render.renderer import render_scene
from marineopt.render.scene import EFFECTS, PRESETS, parse_scene, preset
from marineopt.spectral import auto_key, xyz_to_display_srgb

SIZE = {"width": 48, "height": 32}
REALISTIC = {"width": 240, "height": 135}


def purpose(**sections):
    base = {"surface": {"size_m": 128.0, "resolution": 128}, "render": dict(SIZE)}
    for k, v in sections.items():
        base[k] = {**base.get(k, {}), **v}
    return parse_scene(base)


def _close_steep(**extra):
    # 15 m up looking 32 deg down (no horizon in view), wind 6 m/s, Tw - Ta = -1 C:
    # Monahan 1.59e-5 * 6^2.55 * exp(-0.0861) = 1.59e-5 * 96.4 * 0.9175 = 0.0014 of the sea,
    # under the 0.5 % that the old whole-sea threshold asked for.
    sections = {"wind": {"speed_m_s": 6.0},
                "temperatures": {"air_c": 14.0, "water_c": 13.0},
                "camera": {"height_m": 15.0, "pitch_deg": -32.0, "yaw_deg": 330.0},
                "surface": {"size_m": 150.0, "resolution": 256, "seed": 11}}
    for k, v in extra.items():
        sections[k] = {**sections.get(k, {}), **v}
    return purpose(**sections)


SCENES = {f"preset-{n}": preset(n).replace(render=dict(SIZE)) for n in PRESETS}
SCENES.update({
    "calm-mirror": purpose(wind={"speed_m_s": 0.0}),
    "sun-behind": purpose(sky={"sun_elevation_deg": 35.0, "sun_azimuth_deg": 0.0},
                          camera={"yaw_deg": 180.0, "pitch_deg": -10.0}),
    # a sun below the horizon (a Preetham sky refuses it: a constant sky lights the scene)
    "night-sun": purpose(sky={"model": "constant", "luminance_cd_m2": 1000.0,
                              "sun_elevation_deg": -5.0, "sun_azimuth_deg": 180.0}),
    "deep-bottom": purpose(water={"depth_m": 1000.0, "bottom_albedo": 0.5, "type": "IB"}),
    # the RTE's bottom table (issue 13): a bottom the planner skips must stay invisible
    "deep-bottom-rte": purpose(water={"depth_m": 1000.0, "bottom_albedo": 0.5, "type": "IB",
                                      "transport": "rte"}),
    "mid-bottom-rte": purpose(water={"depth_m": 25.0, "bottom_albedo": 0.3, "type": "II",
                                     "transport": "rte"}),
    "light-breeze": purpose(wind={"speed_m_s": 2.0}),
    "close-steep": _close_steep(),
})
SCENES.update({f"preset-{n}-240x135": preset(n).replace(render=REALISTIC) for n in PRESETS})
SCENES.update({
    "preset-coastal-960x540": preset("coastal"),  # the preset's own size
    "close-steep-960x540": _close_steep(render={"width": 960, "height": 540}),
})


def _lab(xyz, key):
    srgb = xyz_to_display_srgb(np.asarray(xyz, float), key=key, tonemap_method="reinhard_luminance")
    return colour.XYZ_to_Lab(colour.sRGB_to_XYZ(srgb))


def _skipped():
    out = []
    for name, scene in SCENES.items():
        plan = plan_scene(scene)
        out += [(name, e) for e in EFFECTS if not plan.enabled(e)]
    return out


_BASE: dict[str, object] = {}


@pytest.mark.parametrize("name,effect", _skipped())
def test_skipped_effect_is_invisible(name, effect):
    scene = SCENES[name]
    if name not in _BASE:
        _BASE[name] = render_scene(scene)
    base = _BASE[name]
    forced = scene.replace(render={"effects": {**scene.render.effects, effect: "on"}})
    on = render_scene(forced)
    key = auto_key(base.xyz[..., 1])
    de = colour.delta_E(_lab(base.xyz, key), _lab(on.xyz, key), method="CIE 2000")
    assert np.percentile(de, 99) < 1.0, f"{effect} in {name}: p99 Delta E {np.percentile(de, 99):.2f}"


def _forced(scene, effects):
    return scene.replace(render={"effects": {**scene.render.effects, **effects}})


def _visible(base, other):
    key = auto_key(base.xyz[..., 1])
    de = colour.delta_E(_lab(base.xyz, key), _lab(other.xyz, key), method="CIE 2000")
    return float(np.mean(de >= 1.0))


@pytest.mark.parametrize("name,effect", [
    ("preset-coastal-240x135", "reflection_occlusion"),
    ("preset-coastal-960x540", "reflection_occlusion"),
    ("preset-coastal-960x540", "multisampling"),
    ("close-steep-960x540", "reflection_occlusion"),
])
def test_traced_estimate_matches_the_render(name, effect):
    # The planner's contribution for these effects is the fraction of its probe
    # pixels that the effect changes by Delta E 2000 >= 1; rendering the frame with
    # the effect off and on (everything else as planned) must give that fraction
    # within 3 binomial standard errors of the smallest probe (3600 pixels), and an
    # effect that changes 1 % of the pixels or more (the 99th percentile allows
    # less) must be planned. Occlusion changes 1.1-1.3 % of these frames, where the
    # old mean-plane estimate (0.003 relative luminance in the coastal preset)
    # skipped it; multisampling in the coastal preset at 960 x 540 changes 0.99 %.
    scene = SCENES[name]
    plan = plan_scene(scene)
    est = plan.effects[effect]
    assert est.unit == "pixel fraction"
    rest = {k: "on" if d.enabled else "off" for k, d in plan.effects.items() if k != effect}
    off = render_scene(_forced(scene, {**rest, effect: "off"}))
    on = render_scene(_forced(scene, {**rest, effect: "on"}))
    measured = _visible(off, on)
    tol = 3.0 * np.sqrt(measured * (1.0 - measured) / 3600)
    assert abs(est.contribution - measured) <= tol, (est.contribution, measured, tol)
    assert est.enabled or measured < 0.01, (measured, est.reason)


def test_visible_pixel_threshold():
    # 0.01 - 3 sqrt(0.01 * 0.99 / N): N = 14400 -> 0.01 - 3 * 0.000829 = 0.007513;
    # N = 3600 -> 0.01 - 3 * 0.001658 = 0.005025; N = 100 -> below 0, so 0.
    assert visible_pixel_threshold(14400) == pytest.approx(0.0075125, abs=1e-6)
    assert visible_pixel_threshold(3600) == pytest.approx(0.0050250, abs=1e-6)
    assert visible_pixel_threshold(100) == 0.0
    # 3600 of a 240 x 135 frame (32400): the error shrinks by sqrt(28800 / 32399) = 0.9428,
    # 0.01 - 3 * 0.001658 * 0.9428 = 0.0053095; a probe of the whole frame has no error
    assert visible_pixel_threshold(3600, 32400) == pytest.approx(0.0053095, abs=1e-6)
    assert visible_pixel_threshold(384, 384) == 0.01


def test_calm_sea_plan():
    p = plan_scene(SCENES["calm-mirror"])
    assert not p.enabled("waves") and not p.enabled("foam") and not p.enabled("choppy")
    assert "flat mirror" in p.effects["waves"].reason
    assert p.effects["foam"].reason == "needs waves, which is off"


def test_glint_reasons():
    assert not plan_scene(SCENES["night-sun"]).enabled("glint")
    assert "below the horizon" in plan_scene(SCENES["night-sun"]).effects["glint"].reason
    assert not plan_scene(SCENES["sun-behind"]).enabled("glint")
    assert plan_scene(preset("ocean")).enabled("glint")  # the preset looks towards the sun


def test_bottom_decisions():
    assert not plan_scene(SCENES["deep-bottom"]).enabled("bottom")
    assert plan_scene(purpose(water={"depth_m": 0.01, "bottom_albedo": 0.5})).enabled("bottom")
    assert plan_scene(preset("tropical")).enabled("bottom")
    assert not plan_scene(preset("ocean")).enabled("bottom")


def test_foam_follows_monahan():
    # Monahan (paper eq. 2) at 18 m/s and Tw - Ta = 4 C:
    # 1.59e-5 * exp(2.55 ln 18) * exp(0.0861 * 4) = 1.59e-5 * 1588.0 * 1.4111 = 0.03563
    p = plan_scene(preset("storm"))
    assert p.enabled("foam")
    assert "Monahan coverage 0.0356 of the sea" in p.effects["foam"].reason
    assert not plan_scene(preset("crater-lake")).enabled("foam")


def test_foam_close_steep_view_with_whitecaps_is_planned():
    # At 48 x 32 a pixel (21.8 mrad) covers ~0.6 m x 1.2 m of sea 28 m away, one or two
    # 0.59 m cells, and the renderer blends the foam fraction of that footprint: the
    # whitecaps in view brighten far more than the 0.5 % of pixels the planner allows
    # (the old whole-sea rule skipped foam here; forcing it on gave p99 Delta E 5).
    p = plan_scene(_close_steep())
    assert p.enabled("foam"), p.effects["foam"].reason
    assert "in this view foam changes the luminance of" in p.effects["foam"].reason
    assert p.effects["foam"].contribution >= 0.005


def test_foam_far_calm_view_is_skipped():
    # 3 m/s: Monahan 1.59e-5 * 16.5 * exp(0.0861 * 1) = 2.9e-4 of the sea, seen from
    # 8 m up towards the horizon, where foam cells are sub-pixel and sparse.
    scene = purpose(wind={"speed_m_s": 3.0}, camera={"height_m": 8.0, "pitch_deg": -5.0},
                    temperatures={"air_c": 14.0, "water_c": 15.0},
                    render={"width": 960, "height": 540})
    p = plan_scene(scene)
    assert not p.enabled("foam"), p.effects["foam"].reason
    assert p.effects["foam"].contribution < 0.005
    assert "Monahan coverage" in p.effects["foam"].reason


def test_small_close_view_plans_multisampling():
    # 48 x 32, no horizon: a pixel (21.8 mrad) is ~0.6 m x 1.2 m on the sea 28 m away,
    # one to two 0.59 m cells, so sub-pixel positions see different slopes.
    p = plan_scene(_close_steep())
    assert p.effects["multisampling"].reason.startswith("edge pixels (horizon, sun disk) 0 ")
    assert p.enabled("multisampling") and p.spp > 1
    assert "sub-pixel surface detail" in p.effects["multisampling"].reason
    # the same view at 960 x 540 (pixels 20 times finer than the cells): the surface detail
    # alone asks for no multisampling (reflection occlusion off: balanced traces binary
    # occlusion rays, whose per-sample noise is a reason of its own to multisample). One
    # FFT cascade: the finer ones carry waves down to a few centimetres, at the scale of
    # these pixels, which is sub-pixel detail multisampling is for.
    fine = _close_steep(surface={"cascades": 1},
                        render={"width": 960, "height": 540,
                                "effects": {"reflection_occlusion": "off"}})
    assert not plan_scene(fine).enabled("multisampling")


def test_forcing_overrides_and_is_reported():
    s = preset("ocean").replace(render={"effects": {"glint": "off", "foam": "on"}})
    p = plan_scene(s)
    assert not p.enabled("glint") and p.effects["glint"].forced
    assert p.enabled("foam") and p.effects["foam"].forced
    assert "forced on" in p.effects["foam"].reason


def test_multisampling_and_quality():
    assert plan_scene(purpose(render={"spp": 9})).spp == 9
    assert plan_scene(purpose(wind={"speed_m_s": 0.0},
                              render={"width": 960, "height": 540})).spp == 1  # a mirror
    # 48 x 32 with the horizon in view: one row is 1/32 > 1 % of the pixels
    assert plan_scene(purpose()).enabled("multisampling")
    # an explicit spp is honoured, even 1
    assert plan_scene(purpose(render={"spp": 1})).spp == 1
    # each quality's intersection method and wavelengths reach the plan
    for q, settings in QUALITY_SETTINGS.items():
        plan = plan_scene(purpose(render={"quality": q}))
        assert (plan.intersection, plan.wavelengths) == (settings["intersection"],
                                                         settings["wavelengths"])
    assert plan_scene(purpose(render={"quality": "draft", "intersection": "plane"})
                      ).intersection == "plane"  # the scene's method wins


def test_plan_json_ready():
    d = plan_scene(preset("storm")).as_dict()
    assert set(d["effects"]) == set(EFFECTS)
    assert any(k.startswith("estimated_contribution_") for k in d["effects"]["foam"])


def test_draft_quality_never_multisamples_by_itself():
    # draft is the cheap end of the accuracy-vs-time front: the planner keeps it at 1 spp
    # (an explicit spp or a forced effect still wins)
    plan = plan_scene(preset("ocean").replace(render={"quality": "draft"}))
    assert plan.spp == 1 and not plan.enabled("multisampling")
    assert "draft" in plan.effects["multisampling"].reason
