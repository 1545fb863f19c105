"""Ray caster: plane, slope-bounded marching and the triangle-mesh reference."""

from __future__ import annotations

import numpy as np
import pytest

from marineopt.render.intersect import (STEP_SLACK_CELLS, PeriodicSurface, bilinear_periodic,
                                        intersect_march, intersect_mesh, intersect_plane)

L = 16.0
N = 32

# The march and its in-cell solve run in float32: unit round-off 2^-24 = 6e-8 on
# cell coordinates of up to a few tens of cells and distances of up to ~30 m is
# ~2e-6 m here. Hit distances and residuals are held to 1e-5 m: a margin over
# that round-off, and far below anything visible.
F32_TOL_M = 1e-5


def _separable_surface():
    # h = f(x) + g(y) has zero bilinear twist, so each bilinear cell is planar and
    # equals its two triangles exactly: march and mesh must agree to round-off.
    x = np.arange(N) * L / N
    xx, yy = np.meshgrid(x, x)
    k1, k2 = 2 * np.pi * 2 / L, 2 * np.pi * 3 / L
    h = 0.4 * np.sin(k1 * xx) + 0.25 * np.cos(k2 * yy)
    sx = 0.4 * k1 * np.cos(k1 * xx)
    sy = -0.25 * k2 * np.sin(k2 * yy)
    return PeriodicSurface.from_grids(h, sx, sy, size_m=L)


def _random_surface(rng):
    h = rng.normal(size=(N, N)) * 0.2
    return PeriodicSurface.from_grids(h, np.zeros_like(h), np.zeros_like(h), size_m=L)


def _rays(rng, m, min_down=0.05):
    d = rng.normal(size=(m, 3))
    d[:, 2] = -(np.abs(d[:, 2]) + min_down)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def test_plane_exact():
    d = np.array([[0.6, 0.0, -0.8], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    hit = intersect_plane(np.array([0.0, 0.0, 4.0]), d)
    assert hit.hit.tolist() == [True, True, False]
    np.testing.assert_allclose(hit.t[:2], [5.0, 4.0])
    np.testing.assert_allclose(hit.position[:2, 2], 0.0, atol=1e-15)
    assert np.isinf(hit.t[2])


def test_march_matches_mesh_reference(rng):
    s = _separable_surface()
    d = _rays(rng, 600)
    o = np.array([1.0, 2.0, 3.0])
    a = intersect_march(o, d, s)
    b = intersect_mesh(o, d, s)
    assert a.hit.all() and b.hit.all()
    # The refinement solves the cell's quadratic along the ray, exact in the cell
    # up to float32 round-off.
    np.testing.assert_allclose(a.t, b.t, rtol=0.0, atol=F32_TOL_M)


def test_march_is_exact_on_a_twisted_bilinear_field(rng):
    # h = k (x - 16) (y - 16) is bilinear, so node samples reproduce it exactly in
    # every cell (a saddle: each cell is twisted, not planar, unlike the separable
    # field above). Along a ray f(t) = oz + t dz - k X(t) Y(t) is then a quadratic
    # whose smallest positive root is the exact hit, derived here independently:
    # k dx dy t^2 + (k (dx Y0 + dy X0) - dz) t + (k X0 Y0 - oz) = 0.
    n, k = 32, 0.02
    x = np.arange(n, dtype=float)
    xx, yy = np.meshgrid(x, x)
    s = PeriodicSurface.from_grids(k * (xx - 16.0) * (yy - 16.0), np.zeros((n, n)),
                                   np.zeros((n, n)), size_m=float(n))
    o = np.array([14.0, 15.0, 4.0])
    # rays that land well inside the patch (away from the wrap at the edges)
    az = rng.uniform(0.0, 2.0 * np.pi, 400)
    el = np.radians(rng.uniform(20.0, 85.0, 400))
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), -np.sin(el)], axis=1)
    hit = intersect_march(o, d, s)
    x0, y0 = o[0] - 16.0, o[1] - 16.0
    a2 = k * d[:, 0] * d[:, 1]
    a1 = k * (d[:, 0] * y0 + d[:, 1] * x0) - d[:, 2]
    a0 = k * x0 * y0 - o[2]
    disc2 = a1 * a1 - 4.0 * a2 * a0
    disc = np.sqrt(np.maximum(disc2, 0.0))
    roots = np.stack([(-a1 - disc) / (2.0 * a2), (-a1 + disc) / (2.0 * a2)], axis=1)
    t_exact = np.where((roots > 0.0) & (disc2 >= 0.0)[:, None], roots, np.inf).min(axis=1)
    real = np.isfinite(t_exact)
    p = o + np.where(real, t_exact, 0.0)[:, None] * d
    inside = real & (np.abs(p[:, :2] - 16.0).max(axis=1) < 12.0)
    assert inside.sum() > 300
    assert hit.hit[inside].all()
    np.testing.assert_allclose(hit.t[inside], t_exact[inside], rtol=0.0, atol=F32_TOL_M)


def test_cone_grouped_march_gives_the_same_hits(rng):
    # groups of 4 rays within a chord of 1e-3 of their first one (a pixel's
    # samples): the cone start is a safe lower bound, so the hits are the same as
    # ray by ray (to float32 round-off) where the march's slack does not
    # come into play (near field, smooth field)
    s = _separable_surface()
    base = _rays(rng, 300, min_down=0.3)
    jitter = rng.normal(size=(300, 4, 3)) * 2e-4
    jitter[:, 0] = 0.0
    d = base[:, None, :] + jitter
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    chord = np.linalg.norm(d - d[:, :1], axis=2).max()
    d = d.reshape(-1, 3)
    o = np.array([1.0, 2.0, 3.0])
    one = intersect_march(o, d, s)
    four = intersect_march(o, d, s, group=4, group_chord=chord)
    assert one.hit.all() and four.hit.all()
    np.testing.assert_allclose(four.t, one.t, rtol=0.0, atol=F32_TOL_M)
    assert four.steps < one.steps


def test_renderer_cone_groups_lie_within_their_chord_bound():
    # the renderer cones a pair of adjacent pixels' spp samples with chord
    # sqrt(5) * pixel angle (pixel_chord_bound): check it on a wide-angle camera,
    # over the whole image, for single pixels and for the renderer's pairs
    from marineopt.render.camera import PinholeCamera, pixel_chord_bound
    from marineopt.render.renderer import primary_ray_groups, tile_directions

    cam = PinholeCamera.looking(np.array([0.0, 0.0, 5.0]), np.array([1.0, 0.0, -0.3]),
                                fov_deg=100.0, width=64, height=48)
    spp = 16
    d = tile_directions(cam, 7, spp, 0, 0, cam.height)
    one = d.reshape(-1, spp, 3)
    chord1 = np.linalg.norm(one - one[:, :1], axis=2).max()
    assert chord1 <= pixel_chord_bound(cam.pixel_angle_rad)
    assert chord1 > 0.5 * cam.pixel_angle_rad       # the bound is not vacuous
    group, bound = primary_ray_groups(cam, spp)
    assert group == 2 * spp and bound == pixel_chord_bound(cam.pixel_angle_rad, 2)
    pairs = d.reshape(-1, group, 3)
    chord2 = np.linalg.norm(pairs - pairs[:, :1], axis=2).max()
    assert 1.5 * cam.pixel_angle_rad < chord2 <= bound


def test_march_hits_lie_on_surface_and_are_first(rng):
    s = _random_surface(rng)
    d = _rays(rng, 400, min_down=0.02)
    o = np.array([0.3, -0.7, 2.5])
    hit = intersect_march(o, d, s)
    p = hit.position
    resid = np.abs(p[:, 2] - s.height_at(p[:, 0], p[:, 1]))
    # the in-cell solve is exact up to float32 round-off
    assert hit.hit.all() and resid.max() < F32_TOL_M
    # A step's slack (beyond its Lipschitz-safe part, where f >= 0) may clip a crest
    # thinner than the slack: f >= 0 at both ends of that stretch, so the missed
    # penetration is at most Lipschitz * slack / 2.
    f = _f_before_hit(o, d, hit.t, s)
    step = STEP_SLACK_CELLS * s.cell_m / np.maximum(np.hypot(d[:, 0], d[:, 1]), np.abs(d[:, 2]))
    lip = np.abs(d[:, 2]) + s.max_slope * np.hypot(d[:, 0], d[:, 1])
    assert (f.min(axis=1) > -lip * step / 2.0).all()


def _f_before_hit(o, d, t, s):
    ts = t[:, None] * np.linspace(0.0, 0.999, 400)[None, :]
    q = o + ts[..., None] * d[:, None, :]
    return q[..., 2] - s.height_at(q[..., 0], q[..., 1])


def test_march_finds_first_crossing_on_smooth_field(rng):
    # a well-resolved smooth field (8+ cells per wavelength): no crest is thinner
    # than the step's slack, so the first crossing is found
    s = _separable_surface()
    d = _rays(rng, 400, min_down=0.02)
    o = np.array([0.3, -0.7, 2.5])
    hit = intersect_march(o, d, s)
    assert (_f_before_hit(o, d, hit.t, s) > -1e-9).all()


def test_rays_going_up_miss_and_spawned_rays_do_not_rehit(rng):
    s = _separable_surface()
    up = np.array([[0.0, 0.0, 1.0], [0.3, 0.1, 0.9]])
    up /= np.linalg.norm(up, axis=1, keepdims=True)
    assert not intersect_march(np.array([0.0, 0.0, 2.0]), up, s).hit.any()
    # pbrt's re-intersection test: leave the surface upwards from hit points
    d = _rays(rng, 200)
    hit = intersect_march(np.array([0.0, 0.0, 3.0]), d, s)
    start = hit.position + np.array([0.0, 0.0, 1e-3])  # the renderer's spawn offset
    sec = intersect_march(start, np.broadcast_to([0.0, 0.0, 1.0], start.shape), s)
    assert not sec.hit.any()


def test_max_slope_bounds_bilinear_gradient(rng):
    s = _random_surface(rng)
    u = rng.uniform(0, N, 5000)
    v = rng.uniform(0, N, 5000)
    e = 1e-6
    gx = (bilinear_periodic(s.height, u + e, v) - bilinear_periodic(s.height, u - e, v)) / (2 * e)
    gy = (bilinear_periodic(s.height, u, v + e) - bilinear_periodic(s.height, u, v - e)) / (2 * e)
    assert (np.hypot(gx, gy) / s.cell_m <= s.max_slope * (1 + 1e-6)).all()



@pytest.mark.parametrize("seed", [0, 1, 2])
def test_max_slope_is_attained(seed):
    # the least bound: |grad| is convex in a cell, so its maximum is reached at a
    # corner; approached from inside every cell, the corners attain it. (Fields where
    # the largest x and y differences meet at no corner, so that the earlier bound
    # hypot(max |gx|, max |gy|) / dx was 6-14 % above this: seeds 0-2.)
    s = _random_surface(np.random.default_rng(seed))
    i, j = np.meshgrid(np.arange(N), np.arange(N))
    e = 1e-6
    corners = []
    for a in (1e-4, 1 - 1e-4):
        for b in (1e-4, 1 - 1e-4):
            u, v = (i + a).ravel(), (j + b).ravel()
            gx = (bilinear_periodic(s.height, u + e, v) - bilinear_periodic(s.height, u - e, v))
            gy = (bilinear_periodic(s.height, u, v + e) - bilinear_periodic(s.height, u, v - e))
            corners.append(np.hypot(gx, gy) / (2 * e * s.cell_m))
    assert np.max(corners) == pytest.approx(s.max_slope, rel=1e-3)


def test_filtered_slopes_levels(rng):
    sx = rng.normal(size=(N, N)) * 0.1
    sy = rng.normal(size=(N, N)) * 0.2
    s = PeriodicSurface.from_grids(np.zeros((N, N)), sx, sy, size_m=L,
                                   subgrid_slope_variance=0.01)
    x = np.arange(N) * s.cell_m
    f = s.filtered(x, np.zeros(N), np.full(N, 1e-3))  # below one cell: level 0, at the nodes
    # The pyramid is read in float32 (half the memory traffic): each stored moment
    # carries a relative rounding of at most 2^-24 = 6e-8, so the tolerances are
    # float32's: 1e-6 relative on a slope, and on a variance E[s^2] - E[s]^2 an
    # absolute 1e-8 (rounding of moments E[s^2] <= 0.2 here: < 1.2e-8 / 2 each).
    np.testing.assert_allclose(f.sx, sx[0], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(f.var_x, 0.01, atol=1e-8)
    # footprint larger than the patch: the patch mean and its total variance
    g = s.filtered(np.array([3.3]), np.array([7.7]), np.array([1e4]))
    np.testing.assert_allclose(g.sx, sx.mean(), atol=1e-8)
    np.testing.assert_allclose(g.var_y, sy.var() + 0.01, rtol=1e-6)


def test_mip_lookup_mixed_footprints_as_one_at_a_time(rng):
    # pyramid_lookup gathers the level above only for footprints between two levels: a
    # batch mixing footprints under a cell (level 0 alone), between levels and over the
    # patch gives each ray what it gets looked up alone (where every footprint takes the
    # full trilinear path or the level-0 path by itself)
    from marineopt.render.intersect import _moment_pyramid, pyramid_lookup

    pyr = tuple(np.asarray(a, np.float32) for a in _moment_pyramid(rng.normal(size=(N, N, 3))))
    cell = L / N
    m = 64
    x, y = rng.uniform(0, 2 * L, m), rng.uniform(-L, L, m)
    fp = np.concatenate([np.full(m // 4, 0.3 * cell), rng.uniform(cell, 8 * cell, m // 2),
                         np.full(m // 4, 3 * L)])
    batch = pyramid_lookup(pyr, cell, x, y, fp)
    alone = np.concatenate([pyramid_lookup(pyr, cell, x[i:i + 1], y[i:i + 1], fp[i:i + 1])
                            for i in range(m)])
    np.testing.assert_array_equal(batch, alone)
    # and a footprint of sqrt(2) cells (level 1/2) at level-0 node (6, 10) is the mean of
    # that node's value and level 1's bilinear value there (derivation: level-1 node i
    # sits at level-0 coordinate 2 i + 1/2, so level-0 coordinate 6 is level-1 coordinate
    # 2.75: weights 1/4, 3/4 on nodes 2, 3; 10 -> 4.75: 1/4, 3/4 on nodes 4, 5)
    lev0 = pyr[0][10, 6]
    w = np.array([0.25, 0.75])
    lev1 = np.einsum("j,i,jic->c", w, w, pyr[1][4:6, 2:4])
    got = pyramid_lookup(pyr, cell, np.array([6 * cell]), np.array([10 * cell]),
                         np.array([np.sqrt(2.0) * cell]))[0]
    np.testing.assert_allclose(got, 0.5 * (lev0 + lev1), rtol=1e-5, atol=1e-6)
