"""Foam that follows the waves (issue 16): Monahan's coverage, sub-cell soft edges, trails
along the waves, persistence with Monahan's (1971) decay, and no state between frames.

Independent references: Monahan's eq. (2) coverage (paper eq. 2, computed by the library's
tested whitecap_coverage) and the decay table's published 3.85 s / 2.54 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from marineopt.foam import (foam_history_times, foam_opacity, persistent_foam,
                            whitecap_decay_time_monahan1971)
from marineopt.render.scene import preset
from marineopt.render.surface import (FOAM_UPSAMPLE, build_wave_field, foam_coverage,
                                      foam_intensity, foam_texture, zoom_periodic_cubic)
from marineopt.render.trace import traced_surface


def test_decay_time_table():
    # Monahan (1971) via the table: 3.85 s sea water (35 PSU), 2.54 s fresh water
    assert float(whitecap_decay_time_monahan1971(35.0)) == pytest.approx(3.85)
    assert float(whitecap_decay_time_monahan1971(0.0)) == pytest.approx(2.54)
    assert 2.54 < float(whitecap_decay_time_monahan1971(17.5)) < 3.85
    with pytest.raises(ValueError):
        whitecap_decay_time_monahan1971(-1.0)


@pytest.mark.parametrize("r", [2, 3, 4])
def test_texture_upsampling_is_scipys_periodic_cubic_zoom(r):
    # the foam texture's upsampling, done as r phases per axis, against scipy's own
    # general zoom of the same grid (the reference: scipy computes it, not this code)
    from scipy import ndimage

    g = np.random.default_rng(3).random((32, 32)) ** 4   # sparse, peaked, like foam
    ref = ndimage.zoom(g, r, order=3, mode="grid-wrap", grid_mode=True)
    out = zoom_periodic_cubic(g, r)
    assert out.shape == ref.shape == (32 * r, 32 * r)
    np.testing.assert_allclose(out, ref, rtol=0.0, atol=1e-12)


def test_history_window_depends_on_time_only():
    a = foam_history_times(10.0, 3.85, 0.5)
    assert a[0] == 10.0 and a[-1] <= 10.0 - 3 * 3.85
    np.testing.assert_allclose(np.diff(a), -0.5)
    np.testing.assert_array_equal(foam_history_times(10.0, 3.85, 0.5), a)


@pytest.mark.parametrize("cov", [1e-3, 0.0356, 0.2])
def test_opacity_mean_is_the_coverage(cov):
    rng = np.random.default_rng(0)
    f = np.maximum(rng.standard_normal((256, 256)), 0.0) ** 2
    a = foam_opacity(f, cov)
    assert float(a.mean()) == pytest.approx(cov, rel=1e-3)
    assert a.min() >= 0.0 and a.max() <= 1.0
    soft = np.count_nonzero((a > 0) & (a < 1))
    assert soft > 0  # a ramp, not a hard mask
    assert not foam_opacity(f, 0.0).any()


def test_persistent_foam_decays_with_monahans_time():
    # One breaking event at age a contributes e^{-a / tau}: an event 3.85 s old in sea water
    # counts e^-1 of a fresh one.
    b = np.zeros((8, 8))
    b[2, 2] = 1.0
    old = persistent_foam([np.zeros((8, 8)), b], [0.0, 3.85], 1 / 64, decay_time_s=3.85)
    new = persistent_foam([b, np.zeros((8, 8))], [0.0, 3.85], 1 / 64, decay_time_s=3.85)
    assert old[2, 2] / new[2, 2] == pytest.approx(math.exp(-1.0))


@pytest.fixture(scope="module")
def storm():
    return preset("storm")


@pytest.fixture(scope="module")
def storm_surface(storm):
    return traced_surface(storm, waves=True, choppy=True, foam=True, cascades=1)


def test_render_foam_matches_monahan(storm, storm_surface):
    # Monahan (paper eq. 2) at 18 m/s, Tw - Ta = 4 C: 0.0356 of the sea (test_plan derives it)
    cov = foam_coverage(storm)
    assert cov == pytest.approx(0.03563, rel=1e-3)
    tex = storm_surface.foam_pyramid[0]
    assert float(tex.mean()) == pytest.approx(cov, rel=2e-3)
    far = storm_surface.filtered(np.array([1.0]), np.array([2.0]), np.array([1e5]))
    assert float(far.foam[0]) == pytest.approx(cov, rel=2e-3)  # the far field sees Monahan


def test_foam_is_finer_than_the_grid_with_soft_edges(storm_surface):
    tex = storm_surface.foam_pyramid[0]
    n = storm_surface.resolution
    assert tex.shape[0] == FOAM_UPSAMPLE * n
    assert storm_surface.foam_cell_m == pytest.approx(storm_surface.cell_m / FOAM_UPSAMPLE)
    # not constant over the grid's cells (the old foam was whole cells)
    cells = tex.reshape(n, FOAM_UPSAMPLE, n, FOAM_UPSAMPLE)
    within = cells.std(axis=(1, 3))
    assert np.count_nonzero(within > 0.05) > 0.2 * np.count_nonzero(cells.max(axis=(1, 3)) > 0)
    on = tex > 0
    assert np.count_nonzero((tex > 0) & (tex < 1)) > 0.3 * np.count_nonzero(on)  # soft rims


def test_foam_sits_where_the_waves_break(storm):
    """The water breaking now (the coverage's share with the largest breaking indicator:
    minus the Jacobian of the waves longer than 5 % of the peak wavelength) carries on
    average more than 5 times the foam cover of the rest (foam there is new or left by
    earlier breaking; measured 13 times)."""
    from marineopt.foam import foam_opacity
    from marineopt.render.surface import BREAKING_MIN_WAVELENGTH_FRACTION

    field = build_wave_field(storm)
    chop = storm.surface.choppiness
    cov = foam_coverage(storm)
    a = foam_opacity(foam_intensity(storm, field, chop), cov)
    k_max = 2 * math.pi / (BREAKING_MIN_WAVELENGTH_FRACTION * field.peak_wavelength_m)
    b = field.breaking_indicator(storm.surface.time_s, chop, k_max_rad_m=k_max)
    active = b > np.quantile(b, 1 - cov)
    assert a[active].mean() > 5 * a[~active].mean()


def test_foam_trails_along_the_waves(storm):
    """Correlation of the foam cover at a lag of 4 m along the waves' direction is higher
    than across it: streaks along the wind."""
    field = build_wave_field(storm)
    s = field.sample(storm.surface.time_s, choppiness=storm.surface.choppiness)
    tex = foam_texture(storm, foam_intensity(storm, field, storm.surface.choppiness), s)
    cell = storm.surface.size_m / tex.shape[0]
    th = math.radians(storm.wind.waves_towards_deg)
    from marineopt.render.intersect import bilinear_periodic

    rng = np.random.default_rng(2)
    u, v = rng.uniform(0, tex.shape[0], 200000), rng.uniform(0, tex.shape[0], 200000)
    base = bilinear_periodic(tex, u, v)
    lag = 4.0 / cell

    def corr(ex, ey):
        return np.corrcoef(base, bilinear_periodic(tex, u + lag * ex, v + lag * ey))[0, 1]

    along = corr(math.sin(th), math.cos(th))
    across = corr(math.cos(th), -math.sin(th))
    assert along > across + 0.1, (along, across)


def test_foam_is_a_pure_function_of_time_and_persists(storm):
    """Frames may be rendered in any order on any machine: the foam at t is the same bytes
    whether or not other times were computed first; and it persists: foam 1 s apart
    overlaps much more than the instantaneous breaking 1 s apart, and 3 decay times
    (11.6 s) apart much less."""
    field = build_wave_field(storm)
    chop = storm.surface.choppiness

    def at(t):
        return foam_intensity(storm.replace(surface={"time_s": t}), field, chop)

    a = at(20.0)
    at(7.0)
    at(21.0)
    np.testing.assert_array_equal(at(20.0), a)
    np.testing.assert_array_equal(
        foam_intensity(storm.replace(surface={"time_s": 20.0}), build_wave_field(storm), chop), a)

    def overlap(x, y):
        return np.corrcoef(x.ravel(), y.ravel())[0, 1]

    q = 1 - foam_coverage(storm)
    b0 = field.breaking_indicator(20.0, chop)
    b1 = field.breaking_indicator(21.0, chop)
    inst = overlap(b0 > np.quantile(b0, q), b1 > np.quantile(b1, q))
    kept = overlap(a, at(21.0))
    assert kept > inst + 0.2, (kept, inst)
    assert overlap(a, at(20.0 + 11.6)) < 0.5 * kept


@pytest.mark.parametrize("name", ["ocean", "coastal"])
def test_skipped_foam_is_invisible_at_480x270(name):
    """Honesty at a realistic size: where the planner skips the (new) foam, forcing it on
    changes the frame by less than CIE Delta E 2000 = 1 at the 99th percentile."""
    import colour

    from marineopt.render.plan import plan_scene
    from marineopt.render.renderer import render_scene
    from marineopt.spectral import auto_key

    from test_plan import _lab  # noqa: E402

    scene = preset(name).replace(render={"width": 480, "height": 270})
    plan = plan_scene(scene)
    assert not plan.enabled("foam"), plan.effects["foam"].reason
    base = render_scene(scene, plan=plan)
    on = render_scene(scene.replace(render={"effects": {"foam": "on"}}))
    assert on.plan.enabled("foam")
    key = auto_key(base.xyz[..., 1])
    de = colour.delta_E(_lab(base.xyz, key), _lab(on.xyz, key), method="CIE 2000")
    assert np.percentile(de, 99) < 1.0, np.percentile(de, 99)


def test_surface_without_foam_is_a_fresh_build(storm, storm_surface, monkeypatch):
    # The render's surface when the planner turns the foam off is the foam probe's surface
    # without its foam (no second synthesis): equal, array for array, to one built
    # without foam from scratch.
    import dataclasses

    from marineopt.render import trace

    derived = trace._without_foam(storm_surface)
    monkeypatch.setattr(trace, "_WITH_FOAM", {})  # a build, not the derivation
    fresh = trace._traced_surface_cached.__wrapped__(storm.wind, storm.temperatures,
                                                     storm.water, storm.surface, True, True,
                                                     False, 1)
    assert storm_surface.pyramid[0][..., 5].max() > 0 and storm_surface.foam_pyramid
    for f in dataclasses.fields(fresh):
        a, b = getattr(derived, f.name), getattr(fresh, f.name)
        if f.name in ("pyramid", "foam_pyramid"):
            assert len(a) == len(b) and all(np.array_equal(p, q) for p, q in zip(a, b))
        elif f.name == "detail":
            assert len(a) == len(b) == 0
        elif isinstance(a, np.ndarray):
            assert np.array_equal(a, b), f.name
        else:
            assert a == b, f.name
