r"""The ray caster: rays against the tiled periodic ocean surface.

Three accuracy levels (DESIGN.md, "Rendering"):

``plane``
    The mean plane z = 0, shaded with normals from the slope field at the hit
    point (cheap; wave heights are ignored for visibility).
``march`` (the default)
    Height-field marching over the periodic bilinear height field, tiled
    without end. Each step is bounded by the field's maximum slope (a
    Lipschitz bound, so that part of a step cannot pass the first crossing) plus
    a slack of 0.4 cell or 0.4 of the pixel's footprint (so grazing rays
    cost O(log distance) steps); the samples of a pair of pixels first march one bounding
    cone together [4]_, and the crossing is the root of the cell's exact
    quadratic along the ray.
``mesh``
    Exact intersection with the triangle mesh of the patch (two triangles per
    cell, Moller-Trumbore), tiled over the rays' range: the reference.

Far from the camera one pixel covers many waves. A point-sampled slope field
would alias (moire at the horizon, visible tiling of the periodic patch), so
shading reads *filtered* slope moments from a mip pyramid of the periodic
field, at the level of the pixel's footprint: the mean slope and the slope
variance (the LEAN-mapping idea), which the shader turns into the slope
distribution's statistical reflectance, as in Bruneton, Neyret & Holzschuch
(2010).

References
----------
.. [1] E. Bruneton, F. Neyret and N. Holzschuch, "Real-time realistic ocean
   lighting using seamless transitions from geometry to BRDF," Computer
   Graphics Forum 29(2), 487-496, 2010, :doi:`10.1111/j.1467-8659.2009.01618.x`.
.. [2] M. Olano and D. Baker, "LEAN mapping," Proc. ACM SIGGRAPH Symposium on
   Interactive 3D Graphics and Games (I3D), 181-188, 2010,
   :doi:`10.1145/1730804.1730834`.
.. [3] J. C. Hart, "Sphere tracing: a geometric method for the antialiased ray
   tracing of implicit surfaces," The Visual Computer 12(10), 527-545, 1996,
   :doi:`10.1007/s003710050084` (Lipschitz-bounded steps).
.. [4] J. Amanatides, "Ray tracing with cones," Computer Graphics (Proc.
   SIGGRAPH) 18(3), 129-135, 1984, :doi:`10.1145/964965.808589`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from marineopt._typing import FloatArray
from marineopt._vec import bilerp_inplace

__all__ = [
    "SlopeLayer",
    "FilteredSlopes",
    "Hit",
    "PeriodicSurface",
    "bilinear_periodic",
    "intersect",
    "intersect_march",
    "intersect_mesh",
    "intersect_plane",
]

#: How far each march step goes beyond the Lipschitz-safe distance, along the ray's
#: dominant horizontal axis, in cells (in pixel footprints where the footprint is
#: larger): the part of a step not proven clear of the surface. 0.4 against the
#: earlier rule max(Lipschitz step, 0.5 cell) is closer to a march with 1/8-cell
#: steps on every preset (CIEDE2000 99th percentile at 960x540, balanced: ocean 0.72
#: vs 0.90, storm 1.47 vs 1.78, tropical 0.29 vs 0.38, crater-lake 0.24 vs 0.25,
#: coastal 0 vs 0; nearly all of it at the horizon, where one pixel covers many
#: waves) and 5-10 % faster (ocean, storm at 1920x1080). [unitless]
STEP_SLACK_CELLS = 0.4

#: Moment channels of the mip pyramid.
_CH_SX, _CH_SY, _CH_SXX, _CH_SYY, _CH_SXY, _CH_FOAM = range(6)


def bilinear_periodic(grid: FloatArray, u: FloatArray, v: FloatArray) -> FloatArray:
    """Bilinear interpolation of a periodic grid at continuous cell coordinates.

    Parameters
    ----------
    grid : (ny, nx[, C]) ndarray
        Values at the nodes, indexed ``[iy, ix]``; periodic in both axes.
    u, v : ndarray
        Continuous node coordinates along x and y (node ``i`` at ``u = i``). [cells]

    Returns
    -------
    ndarray
        Shape ``u.shape`` (+ ``(C,)``).
    """
    ny, nx = grid.shape[:2]
    fu0 = np.floor(u)
    fv0 = np.floor(v)
    fu = u - fu0
    fv = v - fv0
    if nx & (nx - 1) == 0 and ny & (ny - 1) == 0:  # powers of two: wrap by masking
        small = max(np.abs(fu0).max(initial=0.0), np.abs(fv0).max(initial=0.0)) < 2**30
        it = np.int32 if small else np.int64
        i0 = fu0.astype(it) & (nx - 1)
        j0 = fv0.astype(it) & (ny - 1)
        i1 = (i0 + 1) & (nx - 1)
        j1 = (j0 + 1) & (ny - 1)
    else:
        i0 = fu0.astype(np.int64) % nx
        j0 = fv0.astype(np.int64) % ny
        i1 = (i0 + 1) % nx
        j1 = (j0 + 1) % ny
    if grid.ndim == 3:
        fu = fu[..., None]
        fv = fv[..., None]
        rows = grid.reshape(ny * nx, grid.shape[2])
        r0 = j0 * nx
        r1 = j1 * nx
        g00 = rows.take(r0 + i0, axis=0)
        g01 = rows.take(r0 + i1, axis=0)
        g10 = rows.take(r1 + i0, axis=0)
        g11 = rows.take(r1 + i1, axis=0)
    else:
        flat = grid.ravel()
        r0 = j0 * nx
        r1 = j1 * nx
        g00 = flat.take(r0 + i0)
        g01 = flat.take(r0 + i1)
        g10 = flat.take(r1 + i0)
        g11 = flat.take(r1 + i1)
    if g00.dtype == np.result_type(g00, fu, fv):
        # a + (b - a) f in place: the same operations in the same order (the same bits)
        # without a temporary array per step
        g01 -= g00
        g01 *= fu
        g01 += g00
        g11 -= g10
        g11 *= fu
        g11 += g10
        g11 -= g01
        g11 *= fv
        g11 += g01
        return g11
    a = g00 + (g01 - g00) * fu
    b = g10 + (g11 - g10) * fu
    return a + (b - a) * fv


class FilteredSlopes(NamedTuple):
    """Slope moments over a pixel footprint.

    Attributes
    ----------
    sx, sy : ndarray
        Mean slopes d(eta)/dx, d(eta)/dy. [unitless]
    var_x, var_y, cov_xy : ndarray
        Slope variances and covariance over the footprint, including the
        unresolved (sub-grid) variance. [unitless]
    foam : ndarray
        Fraction of the footprint covered by foam. [unitless]
    foam_albedo : ndarray or None
        Footprint mean of foam cover times the foam's reflectance by its age (None: the
        foam has Koepke's effective reflectance throughout). [unitless]
    """

    sx: FloatArray
    sy: FloatArray
    var_x: FloatArray
    var_y: FloatArray
    cov_xy: FloatArray
    foam: FloatArray
    foam_albedo: FloatArray | None = None


def _moment_pyramid(level0: np.ndarray) -> list[np.ndarray]:
    """Mip pyramid of per-node moments (2 x 2 box averages down to one node)."""
    pyramid = [level0]
    cur = level0
    while cur.shape[0] > 1:
        cur = 0.25 * (cur[0::2, 0::2] + cur[1::2, 0::2] + cur[0::2, 1::2] + cur[1::2, 1::2])
        pyramid.append(cur)
    return pyramid


def _sample_pyramid_level(pyr, lev: int, u0, v0):
    s = 2.0 ** lev
    off = (s - 1.0) / 2.0
    grid = pyr[lev]
    dt = grid.dtype.type
    return bilinear_periodic(grid, (u0 - dt(off)) * dt(1.0 / s), (v0 - dt(off)) * dt(1.0 / s))


_PACKED: dict[int, tuple] = {}


def _packed_pyramid(pyramid) -> tuple[np.ndarray, np.ndarray]:
    """All levels of a mip pyramid in one ``(cells, C)`` float32 array, and each level's
    first row in it (cached on the pyramid's identity; pyramids are never modified)."""
    hit = _PACKED.get(id(pyramid))
    if hit is not None and hit[0] is pyramid:
        return hit[1], hit[2]
    c = pyramid[0].shape[2:] or (1,)
    flat = np.concatenate([np.asarray(lvl, dtype=np.float32).reshape(-1, *c) for lvl in pyramid])
    offsets = np.cumsum([0] + [lvl.shape[0] * lvl.shape[1] for lvl in pyramid[:-1]])
    # one row (all channels of a node) as one opaque item: a 1-D take copies whole rows
    flat = np.ascontiguousarray(flat).view(np.dtype((np.void, 4 * flat.shape[1]))).ravel()
    if len(_PACKED) > 16:
        _PACKED.clear()
    _PACKED[id(pyramid)] = (pyramid, flat, offsets.astype(np.int64))
    return flat, offsets.astype(np.int64)


def pyramid_lookup(pyramid, cell_m: float, x: FloatArray, y: FloatArray,
                   footprint_m: FloatArray) -> np.ndarray:
    """``(M, C)`` float32 averages of a periodic mip ``pyramid`` (float32 levels of side a
    power of two, node 0 at the origin, cell ``cell_m`` [m]) over square footprints of
    side ``footprint_m`` [m] at world positions ``x, y`` [m]: trilinear between the levels
    whose cells bracket the footprint (the top level for a footprint of the whole patch
    or more), all levels gathered at once from one packed array."""
    flat, offsets = _packed_pyramid(pyramid)
    channels = flat.dtype.itemsize // 4
    n_levels = len(pyramid)
    n = pyramid[0].shape[0]
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore"):
        level = np.log2(np.maximum(np.asarray(footprint_m, dtype=float), 1e-300) / cell_m)
    level = np.clip(level, 0.0, n_levels - 1.0)
    l0 = np.minimum(np.floor(level).astype(np.int64), n_levels - 1)
    w = (level - l0).astype(np.float32)
    u = np.mod(x / cell_m, n).astype(np.float32)
    v = np.mod(np.asarray(y, dtype=float) / cell_m, n).astype(np.float32)

    # indices in int32 when the packed pyramid allows (it always does below 2^31 rows)
    it = np.int32 if flat.size < 2**31 else np.int64
    offsets = offsets.astype(it)

    def at(lev, u, v):
        # the arithmetic of a + (b - a) f in place (the same operations in the same order,
        # so the same bits, without a temporary array per step)
        scale = np.ldexp(np.float32(1.0), -lev.astype(np.int32)).astype(np.float32)  # 2^-L
        size = (n >> lev).astype(it)
        off = (1.0 / scale - 1.0) * np.float32(0.5)
        uu = u - off
        uu *= scale
        vv = v - off
        vv *= scale
        fu0 = np.floor(uu)
        fv0 = np.floor(vv)
        uu -= fu0
        vv -= fv0
        fu, fv = uu[:, None], vv[:, None]
        mask = size - 1
        i0 = fu0.astype(it)
        i0 &= mask
        j0 = fv0.astype(it)
        j0 &= mask
        i1 = i0 + 1
        i1 &= mask
        j1 = j0 + 1
        j1 &= mask
        base = offsets[lev]
        r0 = j0 * size
        r0 += base
        r1 = j1 * size
        r1 += base
        g00, g10, g01, g11 = (flat.take(r).view(np.float32).reshape(r.size, channels)
                              for r in (r0 + i0, r0 + i1, r1 + i0, r1 + i1))
        return bilerp_inplace(g00, g10, g01, g11, fv, fu)

    out = at(l0, u, v)
    # the level above only where the footprint lies between two levels (w > 0, so
    # l0 is below the top): a footprint under one cell (level 0, the near field of a
    # coarse grid) or of the whole patch takes level l0 alone, which a + (b - a) 0 is
    upper = np.flatnonzero(w > 0.0)
    if upper.size == w.size:
        b = at(l0 + 1, u, v)
        b -= out
        b *= w[:, None]
        out += b
    elif upper.size:
        a = out.take(upper, axis=0)
        b = at(l0.take(upper) + 1, u.take(upper), v.take(upper))
        b -= a
        b *= w.take(upper)[:, None]
        b += a
        out[upper] = b
    if pyramid[0].ndim == 2:
        out = out[:, 0]
    return out.reshape(x.shape + out.shape[1:])


#: A finer cascade is statistical for footprints of this many of its longest waves or
#: more: the footprint's box filter has then averaged its slopes to their variance, so a
#: ray takes the cascade's whole-patch moments without a lookup (the planner skips a
#: cascade altogether on the same criterion, ``plan.CASCADE_FOOTPRINT_WAVELENGTHS``).
DETAIL_FOOTPRINT_WAVELENGTHS = 2.0


@dataclass(frozen=True)
class SlopeLayer:
    """A finer FFT cascade as the ray caster sees it: a periodic slope field of its own
    period with a mip pyramid of slope moments (``sx, sy, sx^2, sy^2, sx sy``, float32).

    The marcher intersects the coarse cascade's heights only; a layer adds its slopes
    (and, through its pyramid, their variance over a pixel's footprint) to the coarse
    surface's, as production ocean renderers normal-map their finest cascades. Its
    heights, a few centimetres, are kept for :meth:`height_at` (the mesh export).
    """

    size_m: float
    cell_m: float
    height: np.ndarray
    pyramid: tuple[np.ndarray, ...]
    #: Per-axis slope variance and covariance over the whole patch (the top level). [unitless]
    total: tuple[float, float, float, float, float]
    #: Longest waves the layer carries (its band's lower edge); inf: unknown. [m]
    longest_m: float = math.inf

    @classmethod
    def from_grids(cls, height, slope_x, slope_y, *, size_m: float,
                   longest_m: float = math.inf) -> "SlopeLayer":
        """From N x N grids (``[iy, ix]``) of height [m] and slopes [unitless]; ``longest_m``
        the longest waves it carries [m] (footprints of :data:`DETAIL_FOOTPRINT_WAVELENGTHS`
        of them take the whole-patch moments)."""
        h = np.asarray(height, dtype=np.float64)
        sx = np.asarray(slope_x, dtype=np.float64)
        sy = np.asarray(slope_y, dtype=np.float64)
        level0 = np.stack([sx, sy, sx * sx, sy * sy, sx * sy], axis=-1)
        pyr = tuple(np.ascontiguousarray(a, dtype=np.float32) for a in _moment_pyramid(level0))
        top = tuple(float(v) for v in pyr[-1][0, 0])
        return cls(float(size_m), float(size_m) / h.shape[0], h.astype(np.float32), pyr,
                   top, float(longest_m))  # type: ignore[arg-type]

    def moments(self, x: FloatArray, y: FloatArray, footprint_m: FloatArray) -> np.ndarray:
        """``(M, 5)`` float32 slope moments over square footprints of side ``footprint_m`` [m]
        (trilinear in the pyramid; footprints of a patch, or of
        :data:`DETAIL_FOOTPRINT_WAVELENGTHS` of its longest waves, or more take its
        whole-patch values without a lookup)."""
        limit = min(self.size_m, DETAIL_FOOTPRINT_WAVELENGTHS * self.longest_m)
        fp = np.asarray(footprint_m)
        near = fp < limit
        if np.all(near):
            return pyramid_lookup(self.pyramid, self.cell_m, x, y, fp)
        out = np.empty(x.shape + (5,), dtype=np.float32)
        out[...] = self.pyramid[-1][0, 0]
        if np.any(near):
            out[near] = pyramid_lookup(self.pyramid, self.cell_m, x[near], y[near], fp[near])
        return out

    def height_at(self, x: FloatArray, y: FloatArray) -> FloatArray:
        """Bilinear height at world positions (tiled with the layer's period). [m]"""
        return bilinear_periodic(self.height.astype(np.float64), np.asarray(x) / self.cell_m,
                                 np.asarray(y) / self.cell_m)


@dataclass(frozen=True)
class PeriodicSurface:
    """A periodic height field with a mip pyramid of slope moments.

    Built by :func:`marineopt.render.surface.surface_for_scene`. Heights are
    bilinear between nodes ``(x0 + i dx, y0 + j dx)``, repeated with period
    ``size_m`` in x and y.
    """

    size_m: float
    cell_m: float
    x0_m: float
    y0_m: float
    height: FloatArray
    h_min: float
    h_max: float
    max_slope: float
    pyramid: tuple[FloatArray, ...]
    subgrid_slope_variance: float
    #: Finer cascades (:class:`SlopeLayer`) whose slopes add to the coarse grid's.
    detail: tuple = ()
    #: Foam cover texture finer than the grid (mip pyramid of float32 levels, node 0 at
    #: ``(x0_m, y0_m)``) and its cell [m]; empty: the grid's own foam channel.
    foam_pyramid: tuple = ()
    foam_cell_m: float = 0.0
    #: Foam cover times its reflectance by age, on the foam texture's grid (mip pyramid
    #: of float32 levels); empty: Koepke's effective reflectance everywhere.
    foam_albedo_pyramid: tuple = ()

    @classmethod
    def from_grids(cls, height, slope_x, slope_y, *, size_m: float, x0_m: float = 0.0,
                   y0_m: float = 0.0, foam=None, subgrid_slope_variance: float = 0.0,
                   detail: tuple = (), foam_texture=None,
                   foam_albedo_texture=None) -> "PeriodicSurface":
        """Build from N x N grids (``[iy, ix]``) of height [m], slopes [unitless], foam [bool].

        ``subgrid_slope_variance`` is the slope variance per axis of the waves
        shorter than the grid (and the ``detail`` cascades, :class:`SlopeLayer`)
        resolve. [unitless] ``foam_texture``, an M x M grid of foam cover over the patch
        (M a multiple of N), replaces ``foam`` (set to its cell means) for the lookups;
        ``foam_albedo_texture`` (same grid) is that cover times the foam's reflectance.
        """
        height = np.ascontiguousarray(height, dtype=np.float64)
        n = height.shape[0]
        foam_pyr: tuple = ()
        foam_cell = 0.0
        if foam_texture is not None:
            tex = np.asarray(foam_texture, dtype=np.float64)
            r = tex.shape[0] // n
            foam = tex.reshape(n, r, n, r).mean(axis=(1, 3))
            foam_pyr = tuple(np.ascontiguousarray(a, dtype=np.float32)
                             for a in _moment_pyramid(tex))
            foam_cell = float(size_m) / tex.shape[0]
        albedo_pyr: tuple = ()
        if foam_albedo_texture is not None and foam_pyr:
            albedo_pyr = tuple(np.ascontiguousarray(a, dtype=np.float32) for a in
                               _moment_pyramid(np.asarray(foam_albedo_texture, np.float64)))
        if height.shape != (n, n) or n & (n - 1):
            raise ValueError(f"height grid must be N x N with N a power of two, got {height.shape}")
        dx = size_m / n
        sx = np.asarray(slope_x, dtype=np.float64)
        sy = np.asarray(slope_y, dtype=np.float64)
        fm = np.zeros_like(height) if foam is None else np.asarray(foam, dtype=np.float64)
        level0 = np.stack([sx, sy, sx * sx, sy * sy, sx * sy, fm], axis=-1)
        pyramid = [level0]
        cur = level0
        while cur.shape[0] > 1:
            cur = 0.25 * (cur[0::2, 0::2] + cur[1::2, 0::2] + cur[0::2, 1::2] + cur[1::2, 1::2])
            pyramid.append(cur)
        gx = np.roll(height, -1, axis=1) - height
        gy = np.roll(height, -1, axis=0) - height
        # Inside a bilinear cell, grad eta * dx = (gx_j + (gx_{j+1} - gx_j) fv,
        # gy_i + (gy_{i+1} - gy_i) fu) with fu, fv in [0, 1] (gx_j the cell's lower and
        # gx_{j+1} its upper x edge difference, gy_i, gy_{i+1} its left and right y
        # edges): each component is affine, so |grad eta|^2 is convex over the cell and
        # largest at a corner, where it is the pair of edge differences meeting there.
        gx1 = np.roll(gx, -1, axis=0)
        gy1 = np.roll(gy, -1, axis=1)
        corner2 = np.maximum.reduce([gx * gx + gy * gy, gx * gx + gy1 * gy1,
                                     gx1 * gx1 + gy * gy, gx1 * gx1 + gy1 * gy1])
        max_slope = float(math.sqrt(corner2.max()) / dx)
        return cls(float(size_m), dx, float(x0_m), float(y0_m), height, float(height.min()),
                   float(height.max()), max_slope, tuple(pyramid), float(subgrid_slope_variance),
                   tuple(detail), foam_pyr, foam_cell, albedo_pyr)

    @property
    def resolution(self) -> int:
        """Nodes per side. [unitless]"""
        return self.height.shape[0]

    @property
    def n_levels(self) -> int:
        """Levels of the mip pyramid (level 0 is the full grid). [unitless]"""
        return len(self.pyramid)

    def cell_table(self) -> np.ndarray:
        """Per-cell bilinear coefficients for the marcher, one 16-byte item per cell.

        Cell ``(i, j)`` (row ``j * N + i``) holds float32 ``(h00, h10 - h00,
        h01 - h00, h11 - h10 - h01 + h00)``, so that ``h = A + fu (B + D fv) + C fv``
        inside it; viewed as complex128 so that one ``take`` gathers all four.
        Computed once per surface.
        """
        tab = self.__dict__.get("_cell_table")
        if tab is None:
            h = self.height
            h10 = np.roll(h, -1, axis=1)
            h01 = np.roll(h, -1, axis=0)
            h11 = np.roll(h10, -1, axis=0)
            c = np.stack([h, h10 - h, h01 - h, h11 - h10 - h01 + h], axis=-1)
            tab = np.ascontiguousarray(c.reshape(-1, 4), dtype=np.float32).view(np.complex128)
            tab = tab.reshape(-1)
            object.__setattr__(self, "_cell_table", tab)
        return tab

    def height_at(self, x: FloatArray, y: FloatArray) -> FloatArray:
        """Bilinear height at world positions (tiled periodically). [m]"""
        return bilinear_periodic(self.height, (x - self.x0_m) / self.cell_m,
                                 (y - self.y0_m) / self.cell_m)

    def filtered(self, x: FloatArray, y: FloatArray, footprint_m: FloatArray) -> FilteredSlopes:
        """Slope moments averaged over a square footprint of side ``footprint_m`` [m].

        Trilinear in the mip pyramid: the level whose cell equals the footprint.
        """
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        fp = np.broadcast_to(np.asarray(footprint_m, dtype=float), x.shape)
        # float32 lookups (positions reduced modulo the period first, so a float32
        # cell coordinate is exact to ~1e-5 cell; the moments keep float32's 7 digits),
        # all levels gathered at once (pyramid_lookup: the same trilinear arithmetic as
        # a loop over the levels, in one pass)
        out = pyramid_lookup(self._pyramid32(), self.cell_m, (x - self.x0_m).ravel(),
                             (y - self.y0_m).ravel(), fp.ravel()).reshape(x.shape + (6,))
        # channels first, each contiguous, in float64 (the same values as the columns)
        o = np.ascontiguousarray(np.moveaxis(out, -1, 0), dtype=float)
        sx, sy = o[_CH_SX], o[_CH_SY]
        sub = self.subgrid_slope_variance
        var_x = _variance(o[_CH_SXX], sx)
        var_x += sub
        var_y = _variance(o[_CH_SYY], sy)
        var_y += sub
        cov = _covariance(o[_CH_SXY], sx, sy)
        # independent cascades: slopes add, and so do their variances over the footprint
        for layer in self.detail:
            m = np.ascontiguousarray(np.moveaxis(layer.moments(x, y, fp), -1, 0), dtype=float)
            lx, ly = m[0], m[1]
            var_x += _variance(m[2], lx)
            var_y += _variance(m[3], ly)
            cov += _covariance(m[4], lx, ly)
            sx += lx
            sy += ly
        lim = 0.999 * np.sqrt(var_x * var_y)
        cov = np.clip(cov, -lim, lim)
        albedo = None
        if self.foam_pyramid:
            foam = pyramid_lookup(self.foam_pyramid, self.foam_cell_m, x - self.x0_m,
                                  y - self.y0_m, fp).astype(float)
            if self.foam_albedo_pyramid:
                albedo = np.maximum(pyramid_lookup(self.foam_albedo_pyramid, self.foam_cell_m,
                                                   x - self.x0_m, y - self.y0_m, fp), 0.0)
        else:
            foam = o[_CH_FOAM]
        return FilteredSlopes(sx, sy, var_x, var_y, cov, np.clip(foam, 0.0, 1.0), albedo)

    def _pyramid32(self) -> tuple[np.ndarray, ...]:
        """The mip pyramid in float32 (computed once per surface)."""
        p = self.__dict__.get("_pyr32")
        if p is None:
            p = tuple(np.ascontiguousarray(a, dtype=np.float32) for a in self.pyramid)
            object.__setattr__(self, "_pyr32", p)
        return p


class Hit(NamedTuple):
    """Ray-surface intersections.

    Attributes
    ----------
    hit : (M,) bool ndarray
        The ray meets the surface (else it sees the sky).
    t : (M,) ndarray
        Distance along the (unit) ray to the hit; ``inf`` where ``hit`` is False. [m]
    position : (M, 3) ndarray
        Hit points (undefined where ``hit`` is False; set to the origin there). [m]
    steps : int
        Marching iterations used (0 for the plane and the mesh). [unitless]
    """

    hit: np.ndarray
    t: FloatArray
    position: FloatArray
    steps: int


def _variance(m2: FloatArray, m1: FloatArray) -> FloatArray:
    """``max(m2 - m1^2, 0)``: a variance from the mean square and the mean (a new array)."""
    v = m1 * m1
    np.subtract(m2, v, out=v)
    np.maximum(v, 0.0, out=v)
    return v


def _covariance(mxy: FloatArray, mx: FloatArray, my: FloatArray) -> FloatArray:
    """``mxy - mx my``: a covariance from the mean product and the means (a new array)."""
    c = mx * my
    np.subtract(mxy, c, out=c)
    return c


def _cell_index(u, v, mask: int, shift: int):
    """Flat index of the periodic cell holding (u, v) [cells] and the fractions inside it."""
    fu = np.floor(u)
    fv = np.floor(v)
    idx = fv.astype(np.int32)
    idx &= mask
    idx <<= shift
    iu = fu.astype(np.int32)
    iu &= mask
    idx |= iu
    np.subtract(u, fu, out=fu)    # the fractions, in the floors' arrays
    np.subtract(v, fv, out=fv)
    return idx, fu, fv


def _cell_lookup(k, s, table, mask: int, shift: int):
    """The bilinear coefficients (M, 4) float32 and the fractions of the cells that rays
    with march constants ``k`` (rows 0-3: cell coordinates and their rates) reach at ``s``
    [m]: one gather from :meth:`PeriodicSurface.cell_table`."""
    u = k[2] * s
    u += k[0]
    v = k[3] * s
    v += k[1]
    idx, fu, fv = _cell_index(u, v, mask, shift)
    return table.take(idx).view(np.float32).reshape(-1, 4), fu, fv


def _root_in_cell32(k, s, table, mask: int, shift: int):
    """The crossing in the cell holding ``s`` [m] along rays with march constants ``k`` (rows 0-5).

    Inside one bilinear cell, f(s) = z0 + s dz - h(u0 + s du, v0 + s dv) is
    exactly quadratic in s: f + f' x + f'' x^2 / 2 with f'' = -2 D du dv (D the
    cell's bilinear cross term). This evaluates f, f' and f'' at s from one
    gather and takes the quadratic's root nearest along the descent, in the
    stable form x = -2 f / (f' - sqrt(f'^2 - 2 f f'')). Returns ``s + x`` [m]
    (not finite where f' >= 0 or the discriminant is negative) and whether it
    lies in the same cell: then it is the field's crossing, exact up to float32
    round-off (cell coordinates of up to a few hundred cells carry ~1e-7
    relative rounding, so ~1e-6 of the distance).
    """
    f32 = np.float32
    c, fu, fv = _cell_lookup(k, s, table, mask, shift)
    dcross = c[:, 3]
    dh_du = dcross * fv
    dh_du += c[:, 1]
    dh_dv = dcross * fu
    dh_dv += c[:, 2]
    h = fu * dh_du
    h += c[:, 0]
    h += c[:, 2] * fv
    f = k[5] * s
    f += k[4]
    f -= h
    fd = k[5] - dh_du * k[2]
    fd -= dh_dv * k[3]
    fdd = dcross * (f32(-2.0) * k[2] * k[3])
    disc = fd * fd
    disc -= f32(2.0) * fdd * f
    good = fd < 0.0
    good &= disc >= 0.0
    den = fd - np.sqrt(np.maximum(disc, f32(0.0)))
    den[~good] = f32(-1.0)
    x = f32(-2.0) * f / den
    eps = f32(1e-6)
    fu += k[2] * x
    fv += k[3] * x
    good &= fu >= -eps
    good &= fu <= f32(1.0) + eps
    good &= fv >= -eps
    good &= fv <= f32(1.0) + eps
    x += s
    return x, good


def _cell_coord(offset_m, t, d_c, cell: float, n: int):
    """(offset + t d_c) / cell modulo the period n, in float64 [cells]: the float32
    march then keeps cell coordinates small (np.mod is several times slower)."""
    w = t * d_c
    w += offset_m
    w *= 1.0 / cell
    w -= n * np.floor(w * (1.0 / n))
    return w


def _finish(origin: FloatArray, d: FloatArray, hit: np.ndarray, t: FloatArray, steps: int) -> Hit:
    t_hit = np.where(hit, t, 0.0)
    pos = np.empty_like(d)
    origin = np.asarray(origin, dtype=float)
    for i in range(3):   # column by column: broadcasting over rows of 3 is twice as slow
        np.multiply(d[:, i], t_hit, out=pos[:, i])
        pos[:, i] += origin[..., i]
    t_hit[~hit] = np.inf
    return Hit(hit, t_hit, pos, steps)


def intersect_plane(origin: FloatArray, d: FloatArray, surface: PeriodicSurface | None = None) -> Hit:
    """Rays against the mean plane z = 0 (the cheap level).

    Parameters
    ----------
    origin : (3,) or (M, 3) ndarray
        Ray origins, above the plane. [m]
    d : (M, 3) ndarray
        Unit ray directions. [unitless]
    surface : PeriodicSurface, optional
        Unused (the plane ignores heights); accepted so every method has one signature.
    """
    d = np.asarray(d, dtype=float)
    origin = np.broadcast_to(np.asarray(origin, dtype=float), d.shape)
    down = d[:, 2] < 0.0
    t = np.zeros(d.shape[0])
    t[down] = origin[down, 2] / -d[down, 2]
    hit = down & (origin[:, 2] > 0.0)
    return _finish(origin, d, hit, t, 0)


class _MarchGrid(NamedTuple):
    """What the float32 march reads of a :class:`PeriodicSurface`: the per-cell bilinear
    coefficients (:meth:`PeriodicSurface.cell_table`), the index mask and shift of the
    power-of-two period, the cell size [m] and the period [cells]."""

    table: np.ndarray
    mask: int
    shift: int
    cell: float
    n: int


def _height_above(k, s, grid: _MarchGrid):
    """Height [m] above the field of rays with march constants ``k`` (rows 0-5) at ``s`` [m]."""
    c, fu, fv = _cell_lookup(k, s, grid.table, grid.mask, grid.shift)
    h = c[:, 3] * fv
    h += c[:, 1]
    h *= fu
    fv *= c[:, 2]
    h += fv
    h += c[:, 0]
    f = k[5] * s
    f += k[4]
    f -= h
    return f


def _slab_range(origin: FloatArray, d: FloatArray, h_lo: float, h_hi: float, t_min: float):
    """The rays that meet the slab [h_lo, h_hi] of the field's heights: their indices
    ``active`` and the distances [m] where each enters (``t0``) and leaves it (``t_exit``)."""
    dz = d[:, 2]
    if origin.ndim == 1 and origin[2] >= h_hi and t_min <= 0.0:
        # One origin above the slab (primary rays): exactly the descending rays enter
        # it, at (oz - h_max) / -dz.
        active = np.flatnonzero(dz < 0.0)
        inv = -1.0 / dz.take(active)
        t0 = (origin[2] - h_hi) * inv
        t_exit = (origin[2] - h_lo) * inv
        return active, t0, t_exit
    # Parametric range where the ray is inside the slab (level rays that start
    # above the slab never come down to it).
    oz = np.broadcast_to(origin, d.shape)[:, 2]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv = 1.0 / dz
        down = dz < 0.0
        t_enter = np.where(down, np.maximum(t_min, (oz - h_hi) * -inv), t_min)
        t_exit = np.where(down, (oz - h_lo) * -inv,
                          np.where(dz > 0.0, (h_hi - oz) * inv,
                                   np.where(oz > h_hi, -np.inf, np.inf)))
    active = np.flatnonzero(t_exit >= t_enter)
    return active, t_enter.take(active), t_exit.take(active)


def _march_constants(origin: FloatArray, d: FloatArray, active: np.ndarray, t0: FloatArray,
                     surface: PeriodicSurface, pixel_angle_rad: float) -> np.ndarray:
    """Per-ray constants of the float32 march, rows of one (10, K) block so compaction is
    one gather: 0-1 cell coordinates at the slab entry ``t0`` (reduced modulo the period
    in float64), 2-3 their rates [cells/m], 4-5 height at the entry and its rate, 6 the
    Lipschitz factor 1 / (|d_z| + S |d_xy|), 7-9 the step's slack max(c7, c8 + s c9)."""
    f32 = np.float32
    cell = surface.cell_m
    n = surface.resolution
    dx_a, dy_a, dz_a = (d[:, i].take(active) for i in range(3))
    if origin.ndim == 1:
        ox, oy, oz_a = origin
    else:
        origin = np.broadcast_to(origin, d.shape)
        ox, oy, oz_a = (origin[:, i].take(active) for i in range(3))
    consts = np.empty((10, active.size), dtype=f32)
    for row, (o_c, x0_c, d_c) in enumerate(((ox, surface.x0_m, dx_a), (oy, surface.y0_m, dy_a))):
        consts[row] = _cell_coord(o_c - x0_c, t0, d_c, cell, n)
        np.multiply(d_c, 1.0 / cell, out=consts[row + 2], casting="same_kind")
    z0 = t0 * dz_a
    z0 += oz_a
    consts[4] = z0
    consts[5] = dz_a
    dzf = consts[5]
    adz = np.abs(dzf)
    # |d_xy| of the unit direction (sqrt(1 - dz^2): hypot is several times slower;
    # it only scales step bounds, so its rounding near dz = +-1 does not matter)
    dxy_a = dzf * dzf
    np.subtract(f32(1.0), dxy_a, out=dxy_a)
    np.maximum(dxy_a, f32(0.0), out=dxy_a)
    np.sqrt(dxy_a, out=dxy_a)
    lip = dxy_a * f32(surface.max_slope)
    lip += adz
    np.divide(f32(1.0), lip, out=consts[6])
    np.maximum(dxy_a, adz, out=dxy_a)
    np.divide(f32(STEP_SLACK_CELLS), dxy_a, out=dxy_a)   # 1 / dominant component, scaled
    np.multiply(dxy_a, f32(cell), out=consts[7])
    np.maximum(adz, f32(1e-12), out=adz)
    np.divide(f32(pixel_angle_rad), adz, out=adz)          # footprint per metre
    np.multiply(adz, dxy_a, out=consts[9])
    np.multiply(consts[9], t0, out=consts[8], casting="same_kind")
    return consts


def _cone_start(origin: FloatArray, d: FloatArray, surface: PeriodicSurface, grid: _MarchGrid,
                active: np.ndarray, t0: FloatArray, sexit: np.ndarray, group: int,
                group_chord: float, cone_steps: int) -> np.ndarray:
    """Where each active ray starts its own march, relative to its slab entry [m, float32]:
    after its group's bounding cone has been marched (0 for rays of groups that do not
    all descend).

    Cone tracing [4]_: the rays of a group (a few pixels' samples) leave one origin
    o, and the caller guarantees |d_i - c| <= r for c the group's first direction,
    so o + t d_i and o + t c are at most t r apart and each member's height above
    the field is at least f_c(t) - (1 + S) r t: the height of the "virtual ray"
    (c_x, c_y, c_z - (1 + S) r) above the field. That ray is marched with Lipschitz
    steps only (each one safe) from where the steepest member could first enter the
    slab, and every member starts where it stopped: one lookup per group instead of
    one per ray for most of the descent.
    """
    f32 = np.float32
    cell, n = grid.cell, grid.n
    s_cur = np.zeros(active.size, dtype=f32)
    g = d.shape[0] // group
    c = d[::group]
    gi = np.flatnonzero(c[:, 2] < -group_chord)      # groups whose members all descend
    if not gi.size:
        return s_cur
    c = c.take(gi, axis=0)
    dzv = c[:, 2] - (1.0 + surface.max_slope) * group_chord
    # no member descends faster than -c_z + r, so none enters the slab earlier
    tg = np.maximum(origin[2] - surface.h_max, 0.0) / (group_chord - c[:, 2])
    kg = np.empty((6, gi.size), dtype=f32)
    kg[0] = _cell_coord(origin[0] - surface.x0_m, tg, c[:, 0], cell, n)
    kg[1] = _cell_coord(origin[1] - surface.y0_m, tg, c[:, 1], cell, n)
    kg[2] = c[:, 0] * (1.0 / cell)
    kg[3] = c[:, 1] * (1.0 / cell)
    kg[4] = origin[2] + tg * dzv
    kg[5] = dzv
    inv_lip = (1.0 / (surface.max_slope * np.hypot(c[:, 0], c[:, 1]) - dzv)).astype(f32)
    # float32 rounding of f is ~1e-5 m (positions to ~6e-8 of a few hundred
    # cells): each step keeps a margin of 1e-4 cell above it
    margin = f32(1e-4 * cell)
    sg = np.zeros(gi.size, dtype=f32)
    for _ in range(cone_steps):
        fg = _height_above(kg, sg, grid)
        fg -= margin
        np.maximum(fg, f32(0.0), out=fg)
        fg *= inv_lip
        sg += fg
    tstart = np.zeros(g)
    tstart[gi] = tg + sg
    np.subtract(tstart.take(active // group), t0, out=s_cur, casting="same_kind")
    np.maximum(s_cur, f32(0.0), out=s_cur)
    np.minimum(s_cur, sexit, out=s_cur)
    return s_cur


class _MarchState(NamedTuple):
    """Where the march stopped: the brackets ``(ray, s_lo, s_hi, f_lo, f_hi)`` of the rays
    that came within the tolerance of the field (ray = position in ``active``), the
    rays still marching when the step cap was reached (``live_rays`` and their ``s``,
    ``f``), and the steps taken."""

    brackets: list[tuple[np.ndarray, ...]]
    live_rays: np.ndarray
    live_s: np.ndarray
    live_f: np.ndarray
    steps: int


def _march(consts: np.ndarray, sexit: np.ndarray, s_cur: np.ndarray, f_cur: np.ndarray,
           rid: np.ndarray, grid: _MarchGrid, *, max_steps: int, exit_test: bool) -> _MarchState:
    """The slope-bounded float32 march of rays with constants ``consts`` (rows 0-9, see
    :func:`_march_constants`; overwritten: finished rays are parked in it) from ``s_cur``
    (height ``f_cur`` above the field) until each comes within a tolerance of the field
    or leaves the slab at ``sexit`` [m]. ``exit_test``: whether some ray does not
    descend (a descending ray is below every crest at its slab exit, so the exit needs
    its own test only otherwise)."""
    f32 = np.float32
    br: list[tuple[np.ndarray, ...]] = []
    # a ray this close above the field is a hit: its bracket ends there and the
    # crossing solve finds the crossing (or keeps the bracket's end)
    tol_march = f32(1e-6 * max(grid.cell, 1e-9))
    live = np.ones(rid.size, dtype=bool)
    n_live = rid.size
    steps = 0
    f_parked = f32(1e30)
    # Where no ray's footprint grows past a cell inside the slab, the slack is the
    # cell term c7 throughout (3 passes fewer per step).
    footprint_steps = bool(np.any(consts[9] * sexit + consts[8] > consts[7]))
    while n_live and steps < max_steps:
        steps += 1
        # The Lipschitz-safe step plus the slack (STEP_SLACK_CELLS of a cell or of the
        # pixel's footprint, whichever is longer, along the dominant axis).
        step = f_cur * consts[6]
        if footprint_steps:
            slack = consts[9] * s_cur
            slack += consts[8]
            np.maximum(slack, consts[7], out=slack)
            step += slack
        else:
            step += consts[7]
        s_new = step
        s_new += s_cur
        np.minimum(s_new, sexit, out=s_new)
        f_new = _height_above(consts, s_new, grid)
        close = f_new < tol_march
        done = (close | (s_new >= sexit)) if exit_test else close
        # (index arrays and take: boolean indexing is several times slower and holds
        # the GIL for 2-D arrays)
        di = np.flatnonzero(done)
        if di.size:
            ci = np.flatnonzero(close) if exit_test else di   # the rest left the slab
            if ci.size:
                br.append((rid.take(ci), s_cur.take(ci), s_new.take(ci), f_cur.take(ci),
                           f_new.take(ci)))
            live[di] = False
            n_live -= di.size
            # compact only when a quarter of the rays have finished; until then the
            # finished rays are parked: no step, far above the field, never done again
            if n_live < 0.75 * rid.size:
                li = np.flatnonzero(live)
                rid, consts, sexit, s_new, f_new = (rid.take(li), consts.take(li, axis=1),
                                                    sexit.take(li), s_new.take(li),
                                                    f_new.take(li))
                live = np.ones(li.size, dtype=bool)
            else:
                consts[4, di] = f_parked
                consts[6:, di] = 0.0
                sexit[di] = np.inf
                f_new[di] = f_parked
        s_cur, f_cur = s_new, f_new
    if n_live:
        return _MarchState(br, rid[live], s_cur[live], f_cur[live], steps)
    empty = np.zeros(0, dtype=f32)
    return _MarchState(br, rid[:0], empty, empty, steps)


def _solve_brackets(brackets: list[tuple[np.ndarray, ...]], k_all: np.ndarray,
                    grid: _MarchGrid, refine_steps: int) -> tuple[np.ndarray, np.ndarray]:
    """The crossing in each march bracket: (ray positions in ``active``, distance from the
    slab entry [m], float64). ``k_all`` holds every active ray's march constants
    (rows 0-6) by position."""
    f32 = np.float32
    table, mask, shift = grid.table, grid.mask, grid.shift
    r, lo, hi, flo, fhi = (np.concatenate([c[i] for c in brackets]) for i in range(5))
    kb = k_all[:6].take(r, axis=1)
    # 1. the crossing in the cell of the false-position point, in float32 (the
    #    bracket's end where the ray ended just above the field, fhi > 0)
    denom = flo - fhi
    denom[denom <= 0.0] = f32(1.0)
    sm = hi - lo
    sm *= flo
    sm /= denom
    sm += lo
    np.minimum(sm, hi, out=sm)
    sr, ok = _root_in_cell32(kb, sm, table, mask, shift)
    # 2. a root outside that cell is the best guess of where it is: solve again in
    #    the guess's cell (refine_steps solves in all). The crossing lies beyond the
    #    step's Lipschitz-safe part, lo + f(lo) / (|d_z| + S |d_xy|), so the
    #    bracket narrows to the step's slack. Only brackets then at most 2 cells
    #    wide are worth it: wider ones only come from the footprint-scaled slack, so
    #    they are at most STEP_SLACK_CELLS pixel footprints wide, and far from the
    #    camera, where the shading filters the slopes over the footprint, the
    #    false-position point locates the hit to better than a pixel.
    todo = np.flatnonzero(~ok)
    if todo.size:
        lo_n = flo.take(todo) * k_all[6].take(r.take(todo))
        lo_n += lo.take(todo)
        lo[todo] = np.minimum(lo_n, hi.take(todo))
        rate = np.hypot(kb[2].take(todo), kb[3].take(todo))    # cells per metre
        todo = todo[(hi.take(todo) - lo.take(todo)) * rate <= 2.0]
    for _ in range(refine_steps - 1):
        if not todo.size:
            break
        guess = sr[todo]
        guess = np.clip(np.where(np.isfinite(guess), guess, sm[todo]), lo[todo], hi[todo])
        sr[todo], ok_t = _root_in_cell32(kb.take(todo, axis=1), guess, table, mask, shift)
        ok[todo] = ok_t
        todo = todo[~ok_t]
    if todo.size:
        # 3. still unresolved (rough fields): solve in every cell the bracket
        #    crosses, from 9 points along it (at most 0.22 cell apart), and take
        #    the first root inside the bracket
        k9 = np.tile(kb.take(todo, axis=1), 9)            # one solve for all 9 points
        lo_t, hi_t = np.tile(lo[todo], 9), np.tile(hi[todo], 9)
        frac = np.repeat(((np.arange(9) + 0.5) / 9.0).astype(f32), todo.size)
        root, ok_j = _root_in_cell32(k9, lo_t + (hi_t - lo_t) * frac, table, mask, shift)
        slack = f32(1e-6) * (hi_t - lo_t)
        ok_j &= (root >= lo_t - slack) & (root <= hi_t + slack)
        best = np.where(ok_j, root, np.inf).reshape(9, todo.size).min(axis=0)
        found = np.isfinite(best)
        sr[todo[found]] = best[found]
        ok[todo[found]] = True
    return r, np.where(ok, sr, sm).astype(np.float64)


def intersect_march(origin: FloatArray, d: FloatArray, surface: PeriodicSurface, *,
                    pixel_angle_rad: float = 0.0, max_steps: int = 256, refine_steps: int = 3,
                    t_min: float = 0.0, group: int = 1, group_chord: float = 0.0,
                    cone_steps: int = 8) -> Hit:
    r"""Rays against the tiled bilinear height field by slope-bounded marching.

    With :math:`f(t) = o_z + t d_z - \eta(o_{xy} + t d_{xy})` and the field's
    maximum slope :math:`S`, :math:`|f'(t)| \le |d_z| + S |d_{xy}|`, so a step
    :math:`f / (|d_z| + S |d_{xy}|)` cannot pass the first root [3]_. Each step
    goes that far plus a slack of :data:`STEP_SLACK_CELLS` cells or pixel
    footprints (whichever is longer) along the ray's dominant axis, so no ray
    stalls beside a slope and grazing rays take O(log distance) steps; only the
    slack is not proven clear of the surface. The march runs in float32; the
    crossing in its bracket is then the root of the cell's exact quadratic along
    the ray (:func:`_root_in_cell32`), solved again in the cell of the previous
    guess while that root falls outside its cell (hit distances to float32
    precision, ~1e-6 relative).

    Parameters
    ----------
    origin : (3,) or (M, 3) ndarray
        Ray origins. [m]
    d : (M, 3) ndarray
        Unit directions. [unitless]
    surface : PeriodicSurface
    pixel_angle_rad : float
        Angle a pixel subtends; sets the footprint-scaled slack (0: cells only). [rad]
    max_steps, refine_steps : int
        Iteration caps of the march and of the in-cell solves per crossing. [unitless]
    t_min : float
        Start distance (for secondary rays leaving the surface). [m]
    group, group_chord, cone_steps : int, float, int
        With one origin, rays come in groups of ``group`` consecutive rays whose
        unit directions lie within ``group_chord`` (Euclidean distance) of the
        group's first one, which the caller guarantees (the renderer passes the
        samples of two adjacent pixels,
        :func:`~marineopt.render.renderer.primary_ray_groups`): each group's
        bounding cone is first marched
        ``cone_steps`` Lipschitz steps, and its rays start where it stopped. The
        cone start is safe, so the hits do not depend on the grouping except
        through the march's slack. [unitless]

    Returns
    -------
    Hit
    """
    d = np.asarray(d, dtype=float)
    m = d.shape[0]
    origin = np.asarray(origin, dtype=float)
    hit = np.zeros(m, dtype=bool)
    t_out = np.zeros(m)
    # 1. the slab of the field's heights: which rays meet it, and where
    active, t0, t_exit = _slab_range(origin, d, surface.h_min, surface.h_max, t_min)
    # 2. the march runs in float32 relative to each ray's slab entry t0 (positions in
    #    cells reduced modulo the period, heights relative to the entry height, so the
    #    float32 values stay small), one gather per lookup from the per-cell bilinear
    #    coefficient table
    n = surface.resolution
    grid = _MarchGrid(surface.cell_table(), n - 1, int(n).bit_length() - 1, surface.cell_m, n)
    consts = _march_constants(origin, d, active, t0, surface, pixel_angle_rad)
    sexit = (t_exit - t0).astype(np.float32)
    # 3. groups of rays from one origin first march their bounding cone together
    if group > 1 and origin.ndim == 1 and m % group == 0 and active.size:
        s_cur = _cone_start(origin, d, surface, grid, active, t0, sexit, group, group_chord,
                            cone_steps)
    else:
        s_cur = np.zeros(active.size, dtype=np.float32)
    f_cur = _height_above(consts, s_cur, grid)
    rid = np.arange(active.size, dtype=np.int64)   # position in ``active``
    # the march constants (rows 0-6) by position in ``active``, for the crossing solves
    # (the march parks finished rays by overwriting their constants)
    k_all = consts[:7].copy()
    # Rays that start below the surface (never for a camera above the waves).
    start_below = f_cur <= 0.0
    if np.any(start_below):
        hit[active[start_below]] = True
        t_out[active[start_below]] = t0[start_below] + s_cur[start_below]
        ki = np.flatnonzero(~start_below)
        rid, consts, sexit, s_cur, f_cur = (rid.take(ki), consts.take(ki, axis=1),
                                            sexit.take(ki), s_cur.take(ki), f_cur.take(ki))
    # 4. the march
    state = _march(consts, sexit, s_cur, f_cur, rid, grid, max_steps=max_steps,
                   exit_test=bool(np.any(d[:, 2].take(active) >= 0.0)))
    if state.live_rays.size:  # out of steps: take the locally flat estimate within the slab
        r = state.live_rays
        dz_l = d[:, 2].take(active)[r]
        est = np.minimum(t0[r] + state.live_s + state.live_f / np.maximum(np.abs(dz_l), 1e-12),
                         t_exit[r])
        hit[active[r]] = dz_l < 0.0
        t_out[active[r]] = est
    # 5. the crossing in each bracket the march found
    if state.brackets:
        r, sr = _solve_brackets(state.brackets, k_all, grid, refine_steps)
        idx = active[r]
        hit[idx] = True
        t_out[idx] = t0[r] + sr
    return _finish(origin, d, hit, t_out, state.steps)


def _ray_triangles(o, d, v0, v1, v2):
    """Moller-Trumbore distances of rays (o, d) to triangles (v0, v1, v2); inf on a miss. [m]"""
    e1 = v1 - v0
    e2 = v2 - v0
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > 1e-14
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = o - v0
    u = np.einsum("ij,ij->i", s, p) * inv
    q = np.cross(s, e1)
    v = np.einsum("ij,ij->i", d, q) * inv
    t = np.einsum("ij,ij->i", e2, q) * inv
    eps = 1e-12
    good = ok & (u >= -eps) & (v >= -eps) & (u + v <= 1.0 + eps) & (t > 0.0)
    return np.where(good, t, np.inf)


def intersect_mesh(origin: FloatArray, d: FloatArray, surface: PeriodicSurface, *,
                   max_pairs: int = 50_000_000) -> Hit:
    """Rays against the patch's triangle mesh (two triangles per cell), tiled: the reference.

    The exact first intersection with the triangulated height field (the
    surface ``marineopt mesh`` exports, cells split along the (i, j)-(i+1, j+1)
    diagonal), by Moller-Trumbore tests against every cell within one cell of
    the ray's path through the height slab (sampled every half cell). No
    acceleration structure: meant for small reference images (trimesh's ray
    caster would need the optional ``rtree`` package).

    References
    ----------
    T. Moller and B. Trumbore, "Fast, minimum storage ray-triangle
    intersection," Journal of Graphics Tools 2(1), 21-28, 1997,
    :doi:`10.1080/10867651.1997.10487468`.
    """
    d = np.asarray(d, dtype=float)
    m = d.shape[0]
    origin = np.broadcast_to(np.asarray(origin, dtype=float), d.shape)
    dz = d[:, 2]
    hit = np.zeros(m, dtype=bool)
    t_out = np.zeros(m)
    idx = np.nonzero(dz < 0.0)[0]
    if idx.size == 0:
        return _finish(origin, d, hit, t_out, 0)
    o, dd = origin[idx], d[idx]
    t0 = np.maximum(0.0, (o[:, 2] - surface.h_max) / -dd[:, 2])
    t1 = (o[:, 2] - surface.h_min) / -dd[:, 2]
    dxy = np.hypot(dd[:, 0], dd[:, 1])
    cell = surface.cell_m
    n_samp = np.ceil((t1 - t0) * dxy / (0.5 * cell)).astype(np.int64) + 2
    total = int(n_samp.sum()) * 9 * 2
    if total > max_pairs:
        raise ValueError(f"mesh intersection would test {total} ray-triangle pairs "
                         f"(at most {max_pairs}); use intersection 'march' for far views")
    ray = np.repeat(np.arange(idx.size), n_samp)
    first = np.repeat(np.cumsum(n_samp) - n_samp, n_samp)
    k = np.arange(ray.size) - first
    frac = k / np.maximum(n_samp[ray] - 1, 1)
    ts = t0[ray] + frac * (t1[ray] - t0[ray])
    px = o[ray, 0] + ts * dd[ray, 0]
    py = o[ray, 1] + ts * dd[ray, 1]
    ci = np.floor((px - surface.x0_m) / cell).astype(np.int64)
    cj = np.floor((py - surface.y0_m) / cell).astype(np.int64)
    off = np.array([-1, 0, 1])
    ci = (ci[:, None, None] + off[None, :, None]).repeat(3, axis=2).ravel()
    cj = (cj[:, None, None] + off[None, None, :]).repeat(3, axis=1).ravel()
    ray = np.repeat(ray, 9)
    key = np.unique(np.stack([ray, ci, cj], -1), axis=0)
    ray, ci, cj = key[:, 0], key[:, 1], key[:, 2]
    n = surface.resolution
    hgt = surface.height

    def vert(i, j):
        return np.stack([surface.x0_m + i * cell, surface.y0_m + j * cell,
                         hgt[j % n, i % n]], -1)

    a, b, c, e = vert(ci, cj), vert(ci + 1, cj), vert(ci, cj + 1), vert(ci + 1, cj + 1)
    oo, dr = o[ray], dd[ray]
    t = np.minimum(_ray_triangles(oo, dr, a, b, e), _ray_triangles(oo, dr, a, e, c))
    best = np.full(idx.size, np.inf)
    np.minimum.at(best, ray, t)
    ok = np.isfinite(best)
    hit[idx[ok]] = True
    t_out[idx[ok]] = best[ok]
    return _finish(origin, d, hit, t_out, 0)


def intersect(method: str, origin: FloatArray, d: FloatArray, surface: PeriodicSurface, *,
              pixel_angle_rad: float = 0.0, group: int = 1, group_chord: float = 0.0) -> Hit:
    """Dispatch to :func:`intersect_plane`, :func:`intersect_march` (``group`` and
    ``group_chord``: see there) or :func:`intersect_mesh`."""
    if method == "plane":
        return intersect_plane(origin, d, surface)
    if method == "march":
        return intersect_march(origin, d, surface, pixel_angle_rad=pixel_angle_rad, group=group,
                               group_chord=group_chord)
    if method == "mesh":
        return intersect_mesh(origin, d, surface)
    raise ValueError(f"intersection method {method!r} is not one of plane, march, mesh")
