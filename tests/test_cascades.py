"""FFT cascades (marineopt.waves.cascades): sum statistics, no energy counted twice, no
tiling, the renderer's far field unchanged, the planner's choice and its honesty.

Independent references: the spectrum's own moments by quadrature
(``_continuous_moments``: trapezoid over omega, not over the grid), Parseval's sampling
error of a seeded Gaussian field (test_synthesis), and Cox & Munk's (1954) total
mean-square slope, which the statistical remainder must complete.
"""

from __future__ import annotations

import functools
import math
from fractions import Fraction

import colour
import numpy as np
import pytest

from marineopt.render.plan import plan_scene
from marineopt.render.renderer import render_scene
from marineopt.render.scene import parse_scene
from marineopt.render.surface import subgrid_slope_variance, surface_for_scene
from marineopt.render.trace import traced_surface
from marineopt.spectral import auto_key
from marineopt.waves.cascades import CASCADE_PATCH_RATIO, CascadeSet, cascade_sizes
from marineopt.waves.statistics import mean_square_slope_cox_munk1954
from marineopt.waves.synthesis import WaveField

from test_plan import _lab  # noqa: E402


def _sea(u=7.0, fetch=200e3):
    from marineopt.waves.spectrum import (jonswap_hasselmann1973,
                                          jonswap_parameters_hasselmann1973)
    from marineopt.waves.spreading import spreading_cos2s_mitsuyasu1975

    p = jonswap_parameters_hasselmann1973(u, fetch)
    spec = functools.partial(jonswap_hasselmann1973, wind_speed_10m=u, fetch_m=fetch)
    spr = functools.partial(spreading_cos2s_mitsuyasu1975, omega_p=p.omega_p_rad_s,
                            wind_speed_10m=u)
    return spec, spr


def _set(seed=0, cascades=3, size=200.0, n=128, nc=128):
    spec, spr = _sea()
    return CascadeSet.from_spectrum(spec, spr, size_m=size, resolution=n, seed=seed,
                                    cascades=cascades, cascade_resolution=nc)


def _weights(p):
    w = np.full(p.shape[1], 2.0)
    w[0] = w[-1] = 1.0
    return w


# ----------------------------------------------------------------------------- bands
def test_bands_tile_the_wave_numbers_once():
    cs = _set()
    lo = [b[0] for b in cs.bands_rad_m]
    hi = [b[1] for b in cs.bands_rad_m]
    assert lo[0] == 0.0 and lo[1:] == hi[:-1]  # contiguous, disjoint
    for f, (k_lo, k_hi) in zip(cs.fields, cs.bands_rad_m):
        k = np.hypot(f._kx, f._ky)
        carried = f._power_half > 0
        assert np.all((k[carried] >= k_lo) & (k[carried] < k_hi))
        # each band edge is the grid's Nyquist disc: pi N / L
        assert k_hi == pytest.approx(np.pi * f.resolution / f.size_m)


def test_band_is_the_seeded_field_with_the_rest_removed():
    spec, spr = _sea()
    full = WaveField.from_spectrum(spec, spr, size_m=200.0, resolution=64, seed=3)
    band = WaveField.from_spectrum(spec, spr, size_m=200.0, resolution=64, seed=3,
                                   band_rad_m=(0.3, 0.8))
    k = np.hypot(full._kx, full._ky)
    inside = (k >= 0.3) & (k < 0.8)
    np.testing.assert_array_equal(band._p[inside], full._p[inside])
    assert not np.any(band._p[~inside])


def test_one_cascade_is_the_single_patch_unchanged():
    spec, spr = _sea()
    one = _set(cascades=1, seed=5)
    plain = WaveField.from_spectrum(spec, spr, size_m=200.0, resolution=128, seed=5)
    np.testing.assert_array_equal(one.fields[0]._p, plain._p)


# ----------------------------------------------------------------------------- sum statistics
def test_sum_variance_and_slope_variance_match_the_spectrum():
    """Over 12 seeds the summed spatial variance and mean-square slope of the cascades match
    their expectation within 4 standard errors (Parseval: Var of one cascade's sample
    variance is 2 sum P^2, independent cascades add), and the expectations match the
    continuous spectrum's m0 and mss up to the last band edge (quadrature in omega):
    m0 to 1 % (the patch's lowest cells) and mss to 1 % (the discrete annuli)."""
    m = 12
    var, mss = [], []
    for seed in range(m):
        cs = _set(seed=seed)
        samples = [f.sample(3.0) for f in cs.fields]
        var.append(sum(float(np.mean(s.height ** 2)) for s in samples))
        mss.append(sum(float(np.mean(s.slope_x ** 2 + s.slope_y ** 2)) for s in samples))
    se_var = math.sqrt(sum(2 * np.sum(_weights(f._power_half) * f._power_half ** 2)
                           for f in cs.fields) / m)
    se_mss = math.sqrt(sum(
        2 * np.sum(_weights(f._power_half)
                   * ((f._kx.astype(float) ** 2 + f._ky.astype(float) ** 2) * f._power_half) ** 2)
        for f in cs.fields) / m)
    assert abs(np.mean(var) - cs.variance_expected_m2) < 4 * se_var
    assert abs(np.mean(mss) - cs.mss_expected) < 4 * se_mss
    assert cs.variance_expected_m2 == pytest.approx(cs.m0_spectrum_m2, rel=0.01)
    assert cs.mss_expected == pytest.approx(cs.mss_spectrum, rel=0.01)


def test_no_energy_counted_twice():
    """The set's mss equals the spectrum's up to its top band edge within 0.5 %; had the
    coarse grid kept its square corners beyond its Nyquist disc (which cascade 1 carries),
    those slopes would be counted twice and the sum would overshoot by more than 1 %
    (the corners hold 1.5 % of it here)."""
    one, three = _set(cascades=1, n=256, nc=256), _set(cascades=3, n=256, nc=256)
    assert three.mss_expected == pytest.approx(three.mss_spectrum, rel=0.005)
    corners = one.fields[0].mss_expected - three.fields[0].mss_expected
    assert three.mss_expected + corners > 1.01 * three.mss_spectrum
    # the coarse band is the single patch minus its corners, cell for cell
    f1, f3 = one.fields[0], three.fields[0]
    kept = f3._power_half > 0
    np.testing.assert_array_equal(f3._power_half[kept], f1._power_half[kept])


def _scene(cascades=3, **sections):
    base = {"wind": {"speed_m_s": 7.0, "fetch_m": 200e3},
            "surface": {"size_m": 200.0, "resolution": 256, "seed": 7, "cascades": cascades},
            "camera": {"height_m": 2.0, "pitch_deg": -20.0, "yaw_deg": 160.0},
            "render": {"width": 480, "height": 270}}
    for k, v in sections.items():
        base[k] = {**base.get(k, {}), **v}
    return parse_scene(base)


def test_cox_munk_remainder_shrinks_by_what_the_cascades_resolve():
    scene = _scene()
    plan = plan_scene(scene)
    assert plan.cascades == 3
    surf = surface_for_scene(scene, plan=plan)
    cm = float(mean_square_slope_cox_munk1954(7.0))
    fine = sum(f.mss_expected for f, _ in surf.detail)
    sub3 = subgrid_slope_variance(scene, surf.wave_field, [f for f, _ in surf.detail])
    single = surface_for_scene(scene.replace(surface={"cascades": 1}),
                               plan=plan_scene(scene.replace(surface={"cascades": 1})))
    sub1 = subgrid_slope_variance(scene, single.wave_field)
    assert 2 * sub3 == pytest.approx(cm - surf.wave_field.mss_expected - fine, rel=1e-12)
    # the coarse band lost its corners to cascade 1, so the single patch resolves a bit more
    # than the coarse band: the remainder shrinks by the fine cascades less those corners
    assert 0 < 2 * sub3 < 2 * sub1
    assert 2 * (sub1 - sub3) == pytest.approx(
        fine - (single.wave_field.mss_expected - surf.wave_field.mss_expected), rel=1e-9)


def test_far_field_slope_statistics_unchanged_by_the_cascades():
    """A footprint larger than every patch sees the whole surface's slope variance: Cox &
    Munk's total, with or without the cascades (sampled, so to 3 %)."""
    scene = _scene()
    cm = float(mean_square_slope_cox_munk1954(7.0))
    for n in (1, 3):
        ps = traced_surface(scene, waves=True, choppy=False, foam=False, cascades=n)
        assert len(ps.detail) == n - 1
        s = ps.filtered(np.array([3.0]), np.array([5.0]), np.array([1e4]))
        assert float(s.var_x[0] + s.var_y[0]) == pytest.approx(cm, rel=0.03)


# ----------------------------------------------------------------------------- tiling
def test_patch_sizes_are_incommensurate():
    """Periods never realign in view: m patches of cascade i (m = 1..12, 2.4 km of the
    200 m patch) are never within one cell of the finer cascade j of a whole number of
    its patches, so the pair's sum does not repeat where it could be seen. (Any irrational
    ratio has close rational approximations; what matters is the misalignment against
    the finer cascade's smallest wave.)"""
    sizes = cascade_sizes(200.0, 3)
    for i in range(3):
        for j in range(i + 1, 3):
            for m in range(1, 13):
                q = m * sizes[i] / sizes[j]
                miss = abs(q - round(q)) * sizes[j]
                assert miss > sizes[j] / 256, (i, j, m, miss)
    assert CASCADE_PATCH_RATIO == pytest.approx(math.e ** 2)


def _slope_autocovariance(field, rx, ry):
    """Expected sum of the x and y slope autocovariances at lag (rx, ry) [m]: sum over the
    grid of E|h(k)|^2 |k|^2 cos(k.r) (Wiener-Khinchin). [unitless]"""
    p = field._power_half * _weights(field._power_half)[None, :]
    kx, ky = field._kx.astype(float), field._ky.astype(float)
    return float(np.sum(p * (kx * kx + ky * ky) * np.cos(kx * rx + ky * ry)))


def test_no_cascade_tiles_visibly():
    """At the period L_c of cascade c the summed slopes repeat only by cascade c's share of
    the slope variance (the rest of the correlation there is the other cascades' own
    correlation at that distance, which a single random field has too), and that share is
    under one half; a single patch repeats fully at its period. The correlation of the
    renderer's slope lookup (footprint 1 mm, 20000 random points) matches the expected one
    from the cascades' spectra within 0.05."""
    scene = _scene()
    surf = surface_for_scene(scene, plan=plan_scene(scene))
    fields = [surf.wave_field] + [f for f, _ in surf.detail]
    ps = traced_surface(scene, waves=True, choppy=False, foam=False, cascades=3)
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 200, 20000), rng.uniform(0, 200, 20000)
    fp = np.full(x.size, 1e-3)
    base = ps.filtered(x, y, fp)
    total = sum(_slope_autocovariance(f, 0.0, 0.0) for f in fields)
    for c, f in enumerate(fields):
        share = _slope_autocovariance(f, 0.0, 0.0) / total
        assert share < 0.5
        for dx, dy in ((f.size_m, 0.0), (0.0, f.size_m)):
            expected = sum(_slope_autocovariance(g, dx, dy) for g in fields) / total
            others = sum(_slope_autocovariance(g, dx, dy) for g in fields if g is not f) / total
            assert expected - others == pytest.approx(share, rel=1e-9)  # the repeated part
            moved = ps.filtered(x + dx, y + dy, fp)
            corr = np.corrcoef(np.r_[base.sx, base.sy], np.r_[moved.sx, moved.sy])[0, 1]
            assert corr == pytest.approx(expected, abs=0.05), (c, corr, expected)
    single = traced_surface(scene, waves=True, choppy=False, foam=False, cascades=1)
    a = single.filtered(x, y, fp)
    b = single.filtered(x + 200.0, y, fp)
    assert np.corrcoef(a.sx, b.sx)[0, 1] > 0.999


# ----------------------------------------------------------------------------- planner
def test_close_camera_plans_all_cascades_far_view_skips_them():
    near = plan_scene(_scene())
    assert near.enabled("cascades") and near.cascades == 3
    assert "smallest pixel footprint in view" in near.effects["cascades"].reason
    far = plan_scene(_horizon_strip())
    assert not far.enabled("cascades") and far.cascades == 1
    assert "sub-pixel" in far.effects["cascades"].reason
    one = plan_scene(_scene(cascades=1))
    assert not one.enabled("cascades") and "surface.cascades = 1" in one.effects["cascades"].reason
    assert plan_scene(_scene(render={"effects": {"cascades": "off"}})).cascades == 1
    assert near.as_dict()["fft_cascades"] == 3


def _horizon_strip():
    # 20 m up looking 14 deg above the horizon: the sea fills a strip at the bottom of the
    # frame, 4 deg below the horizon at most, where a 480 x 270 pixel covers > 3.1 m of sea
    # (twice the coarse cascade's shortest wave, 1.56 m)
    return _scene(camera={"height_m": 20.0, "pitch_deg": 14.0, "yaw_deg": 160.0})


def test_skipped_cascades_are_invisible_at_480x270():
    scene = _horizon_strip()
    assert not plan_scene(scene).enabled("cascades")
    base = render_scene(scene)
    on = render_scene(scene.replace(render={"effects": {"cascades": "on"}}))
    assert on.plan.cascades == 3
    key = auto_key(base.xyz[..., 1])
    de = colour.delta_E(_lab(base.xyz, key), _lab(on.xyz, key), method="CIE 2000")
    assert np.percentile(de, 99) < 1.0, np.percentile(de, 99)


def test_cascades_show_in_the_near_field_at_480x270():
    """The point of the cascades: from 2 m above a 7 m/s sea they change most of the
    foreground visibly (the single patch's foreground is a smooth blur)."""
    scene = _scene()
    on = render_scene(scene)
    off = render_scene(scene.replace(render={"effects": {"cascades": "off"}}))
    key = auto_key(off.xyz[..., 1])
    de = colour.delta_E(_lab(off.xyz, key), _lab(on.xyz, key), method="CIE 2000")
    assert np.mean(de[135:] >= 1.0) > 0.5


# ----------------------------------------------------------------------------- mesh
def test_mesh_writes_the_combined_surface(tmp_path):
    """``marineopt mesh`` of a scene writes the render's multi-scale surface: at every vertex
    the coarse cascade's height plus each finer cascade's, looked up as the renderer's
    layers do (its surface, built by the planner's choice for the scene's view)."""
    import pyvista as pv
    from click.testing import CliRunner

    from marineopt.cli.main import main
    from marineopt.render.scene import scene_to_toml

    scene = _scene()
    path = tmp_path / "near.toml"
    path.write_text(scene_to_toml(scene))
    out = tmp_path / "near.vts"
    result = CliRunner().invoke(main, ["mesh", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.output
    ps = traced_surface(scene, waves=True, choppy=False, foam=False, cascades=3)
    n = ps.resolution
    xx, yy = np.meshgrid(np.arange(n) * ps.cell_m, np.arange(n) * ps.cell_m)
    expected = ps.height + sum(layer.height_at(xx, yy) for layer in ps.detail)
    got = np.asarray(pv.read(str(out)).point_data["height"]).reshape(n, n)
    np.testing.assert_allclose(got, expected, atol=1e-5)  # float32 layer heights
    assert np.std(got - ps.height) > 1e-3  # the finer cascades are in it
