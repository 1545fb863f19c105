"""The reference RTE solver (marineopt.water.rte): phase functions, the surface scheme, Mobley 1993.

Needs the optional extra ``reference`` (nanodisort); ``make test`` installs it.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate

from marineopt.optics.fresnel import fresnel_dielectric
from marineopt.water import rte

# The solver is the optional extra 'reference', which `make test` installs: a missing or
# broken install fails these tests instead of skipping them.
import nanodisort as nd  # noqa: E402

N = rte.N_WATER_MOBLEY1993


@pytest.fixture(scope="module")
def petzold():
    ang, _ = rte._petzold_table()
    return rte.prepare_phase(rte.phase_petzold_mobley1993, 64, breakpoints_deg=ang)


@pytest.fixture(scope="module")
def rayleigh():
    return rte.prepare_phase(rte.phase_rayleigh, 64)


# ---------------------------------------------------------------- phase functions
def test_rayleigh_and_morel_moments_are_exact():
    # Independent derivation: (1 + p cos^2) = (1 + p/3) P0 + (2p/3) P2, so after
    # normalisation g0 = 1, g1 = 0, g2 = (2p/3) / (5 (1 + p/3)); Rayleigh p = 1 -> g2 = 0.1.
    g = rte.legendre_moments(rte.phase_rayleigh, 6)
    np.testing.assert_allclose(g, [1, 0, 0.1, 0, 0, 0, 0], atol=1e-13)
    p = (1 - 0.09) / (1 + 0.09)
    g = rte.legendre_moments(rte.phase_water_morel1974, 4)
    np.testing.assert_allclose(g, [1, 0, (2 * p / 3) / (5 * (1 + p / 3)), 0, 0], atol=1e-13)


def test_petzold_table_reproduced_at_nodes():
    ang, val = rte._petzold_table()
    keep = ang >= 0.12589  # below it the power law applies (the 0.1-deg node: next assert)
    np.testing.assert_allclose(rte.phase_petzold_mobley1993(ang[keep]), val[keep], rtol=1e-12)
    # below 0.12589 deg: the paper's power law (p. 7491); at 0.1 deg it meets the table to 0.02 %
    b0 = val[1]
    np.testing.assert_allclose(rte.phase_petzold_mobley1993(0.05), b0 * (0.12589 / 0.05) ** 1.346)
    np.testing.assert_allclose(b0 * (0.12589 / 0.1) ** 1.346, val[0], rtol=3e-4)


def test_petzold_normalisation_and_asymmetry(petzold):
    # The paper normalised the table to 1 with the trapezoidal rule; our interpolant keeps that
    # within 0.2 % (see phase_petzold_mobley1993), and prepare_phase removes the rest.
    assert abs(petzold.norm - 1.0) < 2e-3
    assert petzold.moments[0] == pytest.approx(1.0, abs=1e-14)
    # the forward peak carries most of the light: mean cosine well above 0.9
    assert 0.9 < petzold.moments[1] < 0.95


def test_tabulation_is_normalised_for_disort(petzold):
    # cdisort integrates the tabulation linearly in mu and wants (1/2) int p dmu = 1
    assert petzold.mu[0] == -1.0 and petzold.mu[-1] == 1.0 and np.all(np.diff(petzold.mu) > 0)
    assert 0.5 * np.trapezoid(petzold.p, petzold.mu) == pytest.approx(1.0, rel=1e-2)


def test_phase_mixture_weights_by_scattering():
    mix = rte.phase_mixture(1.0, 3.0)
    psi = np.array([1.0, 90.0, 180.0])
    want = 0.25 * rte.phase_water_morel1974(psi) + 0.75 * rte.phase_petzold_mobley1993(psi)
    np.testing.assert_allclose(mix(psi), want)
    with pytest.raises(ValueError, match="b_water"):
        rte.phase_mixture(0.0, 0.0)


# ---------------------------------------------------------------- the surface scheme
def test_critical_angle():
    # sin(theta_c) = 1/n (Snell); 48.27 deg for n = 1.34
    mu_c = rte.critical_cosine(N)
    assert np.degrees(np.arcsin(np.sqrt(1 - mu_c**2))) == pytest.approx(
        np.degrees(np.arcsin(1 / N)), abs=1e-12)
    r = rte._interface_reflectance(np.array([mu_c * 0.999, mu_c * 1.001]), N, 1.0)
    assert r[0] == 1.0 and r[1] < 1.0


def test_energy_conservation_non_absorbing_layer(petzold):
    # omega0 = 1 over a black bottom: the net downward flux Ed - Eu is the same at every depth
    # (nothing is absorbed), and the light that enters = what leaves through the bottom plus
    # what escapes upward through the surface (the rest is internally reflected back).
    r = rte.solve_rte([0.0, 0.5, 2.0], 1.0, petzold, 30.0, bottom_optical_depth=2.0,
                      bottom_albedo=0.0)
    net = r.ed - r.eu
    np.testing.assert_allclose(net, net[-1], rtol=2e-3)
    assert r.eu[-1] == pytest.approx(0.0, abs=1e-9)
    fr = fresnel_dielectric(np.cos(np.radians(30.0)), 1.0, N)
    entered = np.cos(np.radians(30.0)) * fr.t
    assert r.ed[0] == pytest.approx(entered + r.ed_reflected, rel=1e-6)


def test_n2_law_uniform_sky(rayleigh):
    # A uniform sky L over non-scattering water: Ed(0-) = int L T n^2 mu_w dOmega_w over Snell's
    # cone = int L T mu_a dOmega_a (since n^2 mu_w dOmega_w = mu_a dOmega_a) = pi L (1 - r_sky),
    # r_sky the diffuse reflectance for a uniform sky, integrated here independently in the air.
    lsky = 2.0
    r = rte.solve_rte([0.0], 0.0, rayleigh, 0.0, irradiance_normal=0.0, sky_radiance=lsky,
                      bottom_optical_depth=1.0, bottom_albedo=0.0)
    r_sky = integrate.quad(lambda th: fresnel_dielectric(np.cos(th), 1.0, N).r
                           * 2 * np.sin(th) * np.cos(th), 0, np.pi / 2)[0]
    assert r.ed[0] == pytest.approx(np.pi * lsky * (1 - r_sky), rel=1e-5)
    # without the n^2 factor the water would receive 1/n^2 = 0.557 of that
    assert r.ed[0] > 1.5 * np.pi * lsky * (1 - r_sky) / N**2


def test_total_internal_reflection_feedback(rayleigh):
    # A Lambertian bottom of albedo A just below the surface, no scattering: the radiance
    # between them is isotropic, the surface returns the fraction r_w of its flux (TIR beyond
    # the critical angle), so Ed(0-) = Ed_in / (1 - A r_w) (geometric series), with
    # r_w = int_0^1 R(mu) 2 mu dmu = mu_c^2 + (partial reflection inside the cone).
    a = 0.8
    r = rte.solve_rte([0.0], 0.0, rayleigh, 20.0, bottom_optical_depth=1e-7, bottom_albedo=a)
    mu_c = rte.critical_cosine(N)
    inside = integrate.quad(lambda m: fresnel_dielectric(m, N, 1.0).r * 2 * m, mu_c, 1.0)[0]
    r_w = mu_c**2 + inside
    mu_s = np.cos(np.radians(20.0))
    ed_in = mu_s * fresnel_dielectric(mu_s, 1.0, N).t
    assert r.ed[0] == pytest.approx(ed_in / (1 - a * r_w), rel=1e-5)
    assert r.eu[0] == pytest.approx(a * r.ed[0], rel=1e-6)
    # water-leaving radiance: Lu (1 - R) / n^2, with Lu = A Ed / pi (Lambertian)
    r2 = rte.solve_rte([0.0], 0.0, rayleigh, 20.0, bottom_optical_depth=1e-7, bottom_albedo=a,
                       view_zenith_air_deg=[0.0, 45.0])
    lu = a * r2.ed[0] / np.pi
    mu_w = fresnel_dielectric(np.cos(np.radians([0.0, 45.0])), 1.0, N).cos_theta_t
    want = lu * fresnel_dielectric(mu_w, N, 1.0).t / N**2
    np.testing.assert_allclose(r2.lw[:, 0], want, rtol=1e-5)


def test_internal_reflection_raises_lu(petzold):
    on = rte.solve_rte([0.0], 0.9, petzold, 60.0)
    off = rte.solve_rte([0.0], 0.9, petzold, 60.0, internal_reflection=False)
    assert 0.03 < on.lu_nadir[0] / off.lu_nadir[0] - 1 < 0.15


def test_convergence_in_streams_and_nodes(petzold):
    tau = [1.0, 5.0]
    r64 = rte.solve_rte(tau, 0.9, petzold, 60.0, streams=64)
    ang, _ = rte._petzold_table()
    ph96 = rte.prepare_phase(rte.phase_petzold_mobley1993, 96, breakpoints_deg=ang)
    r96 = rte.solve_rte(tau, 0.9, ph96, 60.0, streams=96)
    # irradiances converge; the nadir radiance to about 1 %, as the issue reports for
    # nanodisort's Buras-Emde correction
    np.testing.assert_allclose(r64.ed, r96.ed, rtol=1e-4)
    np.testing.assert_allclose(r64.eou, r96.eou, rtol=2e-3)
    np.testing.assert_allclose(r64.lu_nadir, r96.lu_nadir, rtol=1e-2)
    # the surface's pseudo-beams: 4 per interval agree with 8 to 0.2 %
    r4 = rte.solve_rte(tau, 0.9, petzold, 60.0, interface_nodes=4)
    np.testing.assert_allclose(r4.lu_nadir, r64.lu_nadir, rtol=2e-3)
    np.testing.assert_allclose(r4.ed, r64.ed, rtol=2e-3)


def test_azimuth_of_the_reflected_light(petzold):
    # mirror symmetry about the sun's plane, and the azimuth grid of the pseudo-beams converged
    kw = dict(view_zenith_air_deg=[0.0, 60.0], relative_azimuth_deg=[0.0, 90.0, 270.0, 180.0])
    r24 = rte.solve_rte([0.0], 0.9, petzold, 60.0, **kw)
    np.testing.assert_allclose(r24.lw[:, 1], r24.lw[:, 2], rtol=1e-9)
    np.testing.assert_allclose(r24.lw[0], r24.lw[0, 0], rtol=1e-9)  # looking straight down
    assert r24.lw[1, 0] > r24.lw[1, 3]  # facing the sun (forward scattering) is brighter
    r48 = rte.solve_rte([0.0], 0.9, petzold, 60.0, azimuth_steps=48, **kw)
    np.testing.assert_allclose(r24.lw, r48.lw, rtol=1e-3)


def test_bad_input():
    ph = rte.prepare_phase(rte.phase_rayleigh, 8)
    with pytest.raises(ValueError, match="albedo_single_scattering"):
        rte.solve_rte([1.0], 1.5, ph, 0.0, streams=8)
    with pytest.raises(ValueError, match="sun_zenith_deg"):
        rte.solve_rte([1.0], 0.5, ph, 95.0, streams=8)
    with pytest.raises(ValueError, match="moments"):
        rte.solve_rte([1.0], 0.5, ph, 0.0, streams=16)
    with pytest.raises(ValueError, match="optical depths"):
        rte.solve_rte([3.0], 0.5, ph, 0.0, streams=8, bottom_optical_depth=2.0)


# ---------------------------------------------------------------- Mobley et al. 1993
@pytest.mark.parametrize("case", [(1, 0.9), (1, 0.2), (2, 0.9), (2, 0.2), (6, 0.2)])
def test_mobley1993_canonical_problems(case):
    from marineopt.validation.rte import mobley1993_problem

    from marineopt.validation.rte import KNOWN_DEVIATION_CELLS, aomc_problem2_ed

    res = mobley1993_problem(*case, streams=64)  # the report uses 96 streams
    bad = res.errors > res.tolerances  # tolerance: the models' spread s/x + print precision
    known = np.zeros_like(bad)
    if case in KNOWN_DEVIATION_CELLS:  # Ed at one depth (validation/rte.py, a strict xfail)
        known[np.isclose(res.optical_depth, KNOWN_DEVIATION_CELLS[case]), 0] = True
        assert np.all(bad[known]), "the known deviation is gone: update validation/rte.py"
        # an independent Monte Carlo (AOMC) is nearer the solver than the 1993 average there
        tau_a, ed_a = aomc_problem2_ed(case[1])
        i = int(np.flatnonzero(np.isclose(tau_a, KNOWN_DEVIATION_CELLS[case]))[0])
        ours, pub = res.ours[known][0], res.published[known][0]
        assert abs(ours / ed_a[i] - 1.0) < abs(ours / pub - 1.0)
    assert not np.any(bad & ~known), (res.errors[bad & ~known], res.tolerances[bad & ~known])


def test_missing_extra_names_it(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "nanodisort", None)  # import now raises ImportError
    ph = rte.prepare_phase(rte.phase_rayleigh, 8)
    with pytest.raises(ImportError, match=r"\.\[reference\]"):
        rte.solve_rte([1.0], 0.5, ph, 0.0, streams=8)


def test_render_does_not_import_the_solver():
    import subprocess
    import sys

    code = ("import sys, marineopt.render, marineopt.water; "
            "assert 'nanodisort' not in sys.modules and 'marineopt.water.rte' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_response_cache_reuses_the_surface_and_changes_nothing():
    # The pseudo-beams' responses do not depend on the sun (solve_rte, response_cache): a
    # series of suns with one cache equals the same solves without it, bit for bit, and a
    # different water is not served from the cache.
    ph = rte.prepare_phase(rte.phase_rayleigh, 16)
    kw = dict(streams=16, diffuse_streams=8, interface_nodes=4, azimuth_steps=8,
              view_zenith_air_deg=[0.0, 40.0], relative_azimuth_deg=[0.0, 90.0],
              bottom_optical_depth=2.0, bottom_albedo=0.3)
    cache: dict = {}
    for sz in (10.0, 50.0):
        a = rte.solve_rte([0.0, 1.0], 0.7, ph, sz, response_cache=cache, **kw)
        b = rte.solve_rte([0.0, 1.0], 0.7, ph, sz, **kw)
        np.testing.assert_array_equal(a.lu, b.lu)
        np.testing.assert_array_equal(a.ed, b.ed)
    key = cache["key"]
    c = rte.solve_rte([0.0, 1.0], 0.5, ph, 50.0, response_cache=cache, **kw)
    d = rte.solve_rte([0.0, 1.0], 0.5, ph, 50.0, **kw)
    np.testing.assert_array_equal(c.lu, d.lu)
    assert cache["key"] != key
