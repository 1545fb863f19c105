"""Foam reflectance by age (issue 16): fresh foam as bright as Whitlock et al. (1982)
measured, fading so that the foam population's mean is Koepke's (1984) effective value.

Independent references: the reflectance table (0.55 fresh, Whitlock et al. 1982; Koepke's
efficiency 0.4 and effective 0.22, 11-33 %, both as NASA OBPG's whitecap page gives them)
and the CIE standard overcast sky's luminance distribution L(el) = Lz (1 + 2 sin el) / 3
(CIE S 011/E:2003), whose horizontal illuminance is E = 7/9 pi Lz.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from marineopt.foam import (FRESH_FOAM_REFLECTANCE, KOEPKE_EFFECTIVE_REFLECTANCE_RANGE,
                            WHITECAP_REFLECTANCE, foam_opacity, foam_population_reflectances,
                            foam_reflectance_by_age, foam_reflectance_decay_time,
                            persistent_foam, persistent_foam_terms)
from marineopt.render.scene import preset
from marineopt.render.surface import (build_wave_field, foam_coverage, foam_intensity_reflected,
                                      foam_schedule)


def test_fresh_limit_is_whitlocks_and_koepkes_factor_gives_his_effective_value():
    # Whitlock et al. (1982): 55 % for fresh, dense foam in the visible; Koepke's efficiency
    # factor 0.4 turns it into his effective 22 % (the other table's row)
    assert FRESH_FOAM_REFLECTANCE == 0.55
    assert float(foam_reflectance_by_age(0.0, 2.5)) == 0.55
    assert FRESH_FOAM_REFLECTANCE * 0.4 == pytest.approx(WHITECAP_REFLECTANCE, rel=1e-12)
    assert KOEPKE_EFFECTIVE_REFLECTANCE_RANGE == (0.11, 0.33)


def test_continuous_population_mean_is_koepkes():
    # stationary foam: the area of foam of age a is proportional to exp(-a / tau) (Monahan);
    # the quadrature is independent of the closed form tau_R = tau 0.22 / (0.55 - 0.22)
    tau = 3.85
    tr = foam_reflectance_decay_time(tau)
    assert tr == pytest.approx(2.0 * tau / 3.0, rel=1e-12)  # 0.22 / 0.33 = 2/3 by hand
    num = quad(lambda a: math.exp(-a / tau) * float(foam_reflectance_by_age(a, tr)), 0, np.inf)[0]
    den = quad(lambda a: math.exp(-a / tau), 0, np.inf)[0]
    assert num / den == pytest.approx(0.22, rel=1e-9)


def test_discrete_population_mean_is_koepkes_and_fades_with_age():
    fs = foam_schedule(preset("storm"))
    ages = fs.times_s[0] - fs.times_s
    r = foam_population_reflectances(ages, fs.decay_time_s)
    w = np.exp(-ages / fs.decay_time_s)
    assert float(np.sum(w * r) / np.sum(w)) == pytest.approx(0.22, rel=1e-9)
    assert r[0] == 0.55 and np.all(np.diff(r) < 0) and r[-1] > 0
    # any weights: their weighted mean is Koepke's
    m = np.linspace(3.0, 1.0, ages.size)
    rm = foam_population_reflectances(ages, fs.decay_time_s, m)
    assert float(np.sum(m * rm) / np.sum(m)) == pytest.approx(0.22, rel=1e-9)


def test_a_population_too_young_for_koepkes_mean_keeps_his_constant():
    # one instant (all foam fresh) cannot average to 0.22 by fading: Koepke's constant
    assert math.isinf(foam_reflectance_decay_time(3.85, [0.0]))
    np.testing.assert_array_equal(foam_population_reflectances([0.0], 3.85), [0.22])
    with pytest.raises(ValueError):
        foam_reflectance_by_age(-1.0, 2.0)
    with pytest.raises(ValueError):
        foam_reflectance_decay_time(0.0)


def test_persistent_foam_is_the_sum_of_its_terms(rng):
    b = [rng.standard_normal((16, 16)) for _ in range(3)]
    terms = persistent_foam_terms(b, [0.0, 1.0, 2.0], 0.1, decay_time_s=3.85)
    np.testing.assert_allclose(terms.sum(axis=0),
                               persistent_foam(b, [0.0, 1.0, 2.0], 0.1, decay_time_s=3.85))


def test_storm_foam_cover_has_koepkes_mean_reflectance():
    # The render's foam: the opacity-weighted mean of its reflectance over the sea is
    # Koepke's 0.22 (the weights of the ages are the cover the opacity shows); Monahan's
    # coverage is untouched (the opacity's mean)
    sc = preset("storm")
    field = build_wave_field(sc)
    f, fr = foam_intensity_reflected(sc, field, sc.surface.choppiness)
    cov = foam_coverage(sc)
    alpha = foam_opacity(f, cov)
    assert float(alpha.mean()) == pytest.approx(cov, rel=1e-3)
    on = f > 0
    refl = fr[on] / f[on]
    assert float(np.sum(alpha[on] * refl) / alpha.sum()) == pytest.approx(0.22, rel=1e-6)
    assert refl.max() == pytest.approx(0.55, rel=1e-6) and refl.min() >= 0.0


def test_fresh_foam_outshines_the_overcast_horizon():
    # CIE overcast: horizon L = Lz / 3, E = 7/9 pi Lz. Koepke's 0.22 gives foam 0.17 Lz,
    # darker than the horizon (the grey storm); fresh foam 0.55 gives 0.43 Lz, brighter.
    from marineopt.render.intersect import FilteredSlopes
    from marineopt.render.shade import build_lighting, shade_sea, shade_sky
    from marineopt.spectral import wavelength_grid

    sc = preset("storm")
    lt = build_lighting(sc, wavelength_grid(41))
    zen = shade_sky(lt, np.array([[0.0, 0.0, 1.0]]), xyz=True)[0, 1]
    hor = shade_sky(lt, np.array([[1.0, 0.0, 1e-9]]) / np.hypot(1.0, 1e-9), xyz=True)[0, 1]
    assert hor / zen == pytest.approx(1.0 / 3.0, rel=1e-3)
    d = np.array([[0.0, math.cos(math.radians(14)), -math.sin(math.radians(14))]])
    z = np.zeros(1)
    one = np.ones(1)

    def y(albedo):
        s = FilteredSlopes(z, z, z + 0.05, z + 0.05, z, one, albedo)
        return shade_sea(lt, d, s, glint_on=False, bottom_on=False, xyz=True)[0, 1]

    fresh, koepke = y(0.55 * one), y(None)
    assert fresh / zen == pytest.approx(0.55 * 7.0 / 9.0, rel=1e-2)
    assert koepke / zen == pytest.approx(0.22 * 7.0 / 9.0, rel=1e-2)
    assert fresh > hor > koepke
    # aged foam (a lace over part of its cover) is never darker than the bare sea
    bare = shade_sea(lt, d, FilteredSlopes(z, z, z + 0.05, z + 0.05, z, z), glint_on=False,
                     bottom_on=False, xyz=True)[0, 1]
    assert y(0.01 * one) >= bare


def test_render_texture_reflectance_is_koepkes():
    # The texture the renderer looks up (4x finer, its own opacity threshold) is what the
    # ages' shares are taken on (through the transpose of the upsampling), so its
    # cover-weighted reflectance is Koepke's 0.22, to his printed precision (two decimals:
    # +-0.005; only the upsampling's clipping separates it from exact); fresh foam reaches
    # Whitlock's 0.55
    from marineopt.render.trace import traced_surface

    ps = traced_surface(preset("storm"), waves=True, choppy=True, foam=True, cascades=1)
    alpha = ps.foam_pyramid[0].astype(float)
    albedo = ps.foam_albedo_pyramid[0].astype(float)
    mean_r = float(albedo.sum() / alpha.sum())
    assert mean_r == pytest.approx(0.22, abs=0.005)
    lo, hi = KOEPKE_EFFECTIVE_REFLECTANCE_RANGE
    assert lo <= mean_r <= hi
    opaque = alpha > 0.99
    assert float((albedo[opaque] / alpha[opaque]).max()) == pytest.approx(0.55, rel=1e-3)
    assert np.all(albedo <= 0.55 * alpha + 1e-6)


@pytest.mark.parametrize("r", [2, 4])
def test_texture_upsampling_transpose(rng, r):
    # <zoom(a), b> = <a, zoom^T(b)> for any a, b: the identity that defines the transpose
    from marineopt.render.surface import zoom_periodic_cubic, zoom_periodic_cubic_adjoint

    a, b = rng.random((16, 16)), rng.random((16 * r, 16 * r))
    assert float(np.sum(zoom_periodic_cubic(a, r) * b)) == pytest.approx(
        float(np.sum(a * zoom_periodic_cubic_adjoint(b, r))), rel=1e-12)


def test_sheet_resampling_transpose(rng):
    # the same identity for the choppy sheet's resampling of the storm's grid
    from marineopt.render.surface import _resample_with_sheet, _resample_with_sheet_adjoint

    sc = preset("storm")
    smp = build_wave_field(sc).sample(sc.surface.time_s, choppiness=sc.surface.choppiness)
    a, b = rng.random((2, smp.resolution, smp.resolution))
    assert float(np.sum(_resample_with_sheet(a, smp) * b)) == pytest.approx(
        float(np.sum(a * _resample_with_sheet_adjoint(b, smp))), rel=1e-12)
