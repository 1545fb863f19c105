"""The per-ray pipeline: the scene's traced surface, sample placement, intersection and shading.

Below both the planner and the render loop, so data flows one way (scene ->
plan -> surface -> rays -> shading -> image): :func:`traced_surface` gives the
ray caster's surface of a scene (cached, so the planner's probe and the render
share it), :func:`pixel_sample_directions` places a pixel's samples, and
:func:`trace_rays` intersects rays with the surface and shades them. The
render's tiles (:mod:`marineopt.render.renderer`) and the planner's traced
probe (:mod:`marineopt.render.plan`) both call it, so the probe sees exactly
what the render does.
"""

from __future__ import annotations

import functools
import time
from types import SimpleNamespace
from typing import Any, NamedTuple

import numpy as np

from marineopt._typing import FloatArray
from marineopt.render.intersect import (FilteredSlopes, PeriodicSurface, intersect,
                                        intersect_march)
from marineopt.render.shade import mean_facet, shade_sea, shade_sky
from marineopt.render.surface import periodic_surface, surface_for_scene

__all__ = ["FOOTPRINT_SCALE", "OCCLUSION_RAY_MAX_FOOTPRINT_CELLS", "SHADE_RAYS", "add_trace_stats",
           "pixel_means", "pixel_sample_directions", "subpixel_offsets", "trace_rays",
           "trace_stats", "traced_surface"]

#: Rays shaded at once (bounds the working memory: about 2 kB per ray at 16 wavelengths).
SHADE_RAYS = 1 << 15

#: Scale of the pixel footprint used to filter the slopes (1 = the pixel; 0 would
#: point-sample the slope field and alias in the far field: tests use it to show that).
FOOTPRINT_SCALE = 1.0

#: Secondary occlusion rays are traced where the footprint is below this many cells
#: (farther out the statistical Smith term accounts for occlusion).
OCCLUSION_RAY_MAX_FOOTPRINT_CELLS = 1.0


def traced_surface(scene, *, waves: bool, choppy: bool, foam: bool,
                   cascades: int = 1) -> PeriodicSurface:
    """The ray caster's surface of ``scene`` with the planned waves, choppiness and foam.

    :func:`~marineopt.render.surface.surface_for_scene` then
    :func:`~marineopt.render.surface.periodic_surface`, cached (a few entries) on
    the scene sections the surface depends on (wind, temperatures, water,
    surface) and the three switches and the planned number of FFT cascades: the
    planner's probe and the render that follows share one surface, and renders of
    one scene with different shading effects reuse it. Treat it as read-only.
    """
    return _traced_surface_cached(scene.wind, scene.temperatures, scene.water, scene.surface,
                                  bool(waves), bool(choppy), bool(foam), int(cascades))


#: The last few surfaces built with foam, by the other keys of
#: :func:`_traced_surface_cached`: the planner's foam probe builds one, and when it plans
#: the foam off the render's surface is that one without its foam (:func:`_without_foam`)
#: instead of a second synthesis of the same waves.
_WITH_FOAM: dict = {}


@functools.lru_cache(maxsize=4)
def _traced_surface_cached(wind, temperatures, water, surface, waves: bool, choppy: bool,
                           foam: bool, cascades: int = 1) -> PeriodicSurface:
    from marineopt.render.scene import Scene

    key = (wind, temperatures, water, surface, waves, choppy, cascades)
    if not foam and key in _WITH_FOAM:
        return _without_foam(_WITH_FOAM[key])
    scene = Scene(wind=wind, temperatures=temperatures, water=water, surface=surface)
    switches = {"waves": waves, "choppy": choppy, "foam": foam}
    plan = SimpleNamespace(enabled=switches.__getitem__, cascades=cascades)
    ps = periodic_surface(scene, surface_for_scene(scene, plan=plan))
    if foam:
        if len(_WITH_FOAM) >= 4:
            _WITH_FOAM.pop(next(iter(_WITH_FOAM)))
        _WITH_FOAM[key] = ps
    return ps


def _without_foam(ps: PeriodicSurface) -> PeriodicSurface:
    """``ps`` as built without foam: the same waves (foam changes none of the heights,
    slopes or cascades), the slope pyramid's foam channel zero and no foam textures. The
    pyramid's levels are per-channel means, so the other channels are those of a build
    without foam, bit for bit."""
    import dataclasses

    pyramid = []
    for level in ps.pyramid:
        level = level.copy()
        level[..., 5] = 0.0
        pyramid.append(level)
    return dataclasses.replace(ps, pyramid=tuple(pyramid), foam_pyramid=(),
                               foam_albedo_pyramid=(), foam_cell_m=0.0)


def pixel_sample_directions(cam, px, py, spp: int, key) -> FloatArray:
    """Unit directions of ``spp`` consecutive samples in each pixel ``(px, py)`` [pixels].

    One sample at the pixel centre, or, for ``spp > 1``, jittered samples from a
    generator seeded by ``key`` (:func:`subpixel_offsets`).
    """
    ii = np.repeat(np.asarray(px), spp).astype(float)
    jj = np.repeat(np.asarray(py), spp).astype(float)
    ox, oy = subpixel_offsets(ii.size // spp, spp, key)
    return cam.ray_directions(ii + ox, jj + oy)


def subpixel_offsets(n_pixels: int, spp: int, key) -> tuple[FloatArray, FloatArray]:
    """Offsets in [0, 1) of ``spp`` consecutive samples in each of ``n_pixels`` pixels [pixels].

    The centre (0.5, 0.5) for one sample. Otherwise jittered from a generator
    seeded by ``key``: stratified on a sqrt(spp) x sqrt(spp) grid when spp is a
    square; else N-rooks (a Latin square per pixel: each sample alone in its
    column and in its row of an spp x spp grid, columns in order, rows in a
    random order), which stratifies both axes for any spp.
    """
    n = n_pixels * spp
    if spp == 1:
        return np.full(n, 0.5), np.full(n, 0.5)
    rng = np.random.default_rng(key)
    s = np.tile(np.arange(spp), n_pixels)
    k = int(round(spp ** 0.5))
    if k * k == spp:
        ox = ((s % k) + rng.random(n)) / k
        oy = ((s // k) + rng.random(n)) / k
    else:
        rows = rng.permuted(np.broadcast_to(np.arange(spp), (n_pixels, spp)), axis=1).ravel()
        ox = (s + rng.random(n)) / spp
        oy = (rows + rng.random(n)) / spp
    return ox, oy


def trace_stats() -> dict[str, Any]:
    """Fresh counters for :func:`trace_rays`: rays, the largest march step count, and
    seconds [s] of intersection and shading."""
    return {"rays_primary": 0, "rays_occlusion": 0, "march_steps_max": 0,
            "seconds_intersect": 0.0, "seconds_shade": 0.0}


def add_trace_stats(total: dict[str, Any], part: dict[str, Any]) -> None:
    """Add one tile's :func:`trace_stats` counters into ``total`` (maxima for step counts)."""
    for key in ("rays_primary", "rays_occlusion", "seconds_intersect", "seconds_shade"):
        total[key] += part[key]
    total["march_steps_max"] = max(total["march_steps_max"], part["march_steps_max"])


def pixel_means(xyz: FloatArray, spp: int) -> FloatArray:
    """Per-pixel means of ``spp`` consecutive samples: (M * spp, 3) -> (M, 3).

    Summed sample by sample (a mean over a short middle axis is several times slower).
    """
    if spp == 1:
        return xyz
    samples = xyz.reshape(-1, spp, 3)
    out = samples[:, 0].copy()
    for k in range(1, spp):
        out += samples[:, k]
    out /= spp
    return out


def trace_rays(scene, plan, effects, lighting, psurf, origin, d, pix, stats, *, group: int = 1,
               group_chord: float = 0.0, seabed=None) -> FloatArray:
    """Absolute XYZ [cd m^-2] seen along rays ``d`` (M, 3) from ``origin`` [m]: the
    renderer's whole per-ray pipeline, used by
    :func:`~marineopt.render.renderer.render_scene`'s tiles and by the planner's probe
    (``plan._traced_probe``), so that the probe sees what the render does.

    ``plan`` needs ``intersection`` and ``occlusion_rays``; ``effects`` maps effect
    names to on/off; ``lighting`` is :func:`~marineopt.render.shade.build_lighting`'s,
    ``psurf`` the scene's :class:`~marineopt.render.intersect.PeriodicSurface`
    (:func:`traced_surface`), ``pix``
    the pixel angle [rad]. Counters and seconds are added to ``stats``
    (:func:`trace_stats`). ``group``, ``group_chord``: as for
    :func:`~marineopt.render.intersect.intersect_march` (see
    :func:`~marineopt.render.renderer.primary_ray_groups`). ``seabed``: the frame's
    textured bottom (:func:`marineopt.render.seabed.build_seabed`), None for eq. (6)'s
    uniform one.
    """
    rad = np.empty((d.shape[0], 3))
    t_a = time.perf_counter()
    # groups of ``group`` consecutive rays within ``group_chord`` (see intersect_march)
    hit = intersect(plan.intersection, origin, d, psurf, pixel_angle_rad=pix, group=group,
                    group_chord=group_chord)
    t_b = time.perf_counter()
    stats["rays_primary"] += d.shape[0]
    stats["march_steps_max"] = max(stats["march_steps_max"], hit.steps)
    # the footprint-filtered slopes and the occlusion rays of all the sea rays at once
    # (one occlusion march per batch: its last few rays' steps cost the same for any
    # number of rays), then the shading in chunks of SHADE_RAYS (its spectral
    # temporaries are ~2 kB per ray)
    idx = np.flatnonzero(hit.hit)
    sea = _sea_terms(plan, effects, psurf, d.take(idx, axis=0), hit.position.take(idx, axis=0),
                     hit.t.take(idx), pix, stats)
    for c0 in range(0, d.shape[0], SHADE_RAYS):
        c1 = min(d.shape[0], c0 + SHADE_RAYS)
        k0, k1 = np.searchsorted(idx, (c0, c1))
        rad[c0:c1] = _shade_hits(effects, lighting, d[c0:c1], hit.hit[c0:c1],
                                 sea.chunk(k0, k1), pix, seabed, origin=origin)
    t_c = time.perf_counter()
    stats["seconds_intersect"] += t_b - t_a
    stats["seconds_shade"] += t_c - t_b
    return rad


class _SeaTerms(NamedTuple):
    """What the shading of rays that meet the sea needs besides the lighting, one row
    per such ray: directions, hit points [m], pixel footprints [m], the filtered slopes
    and the traced occlusion (None: not traced)."""

    d: FloatArray
    position: FloatArray
    footprint_m: FloatArray
    slopes: FilteredSlopes
    occluded: FloatArray | None

    def chunk(self, k0: int, k1: int) -> "_SeaTerms":
        """Rows ``k0:k1`` (views)."""
        sl = type(self.slopes)(*(None if a is None else a[k0:k1] for a in self.slopes))
        return _SeaTerms(self.d[k0:k1], self.position[k0:k1], self.footprint_m[k0:k1], sl,
                         None if self.occluded is None else self.occluded[k0:k1])


def _sea_terms(plan, effects, psurf, dh, p, t, pix, stats) -> _SeaTerms:
    """The footprints, filtered slopes and reflection occlusion of rays ``dh`` that meet
    the sea at ``p`` [m], ``t`` [m] along them."""
    # Footprint of the pixel on the surface, along the view (the larger side).
    footprint = FOOTPRINT_SCALE * t * pix / np.maximum(np.abs(dh[:, 2]), 1e-6)
    slopes = psurf.filtered(p[:, 0], p[:, 1], footprint)
    occluded = None
    if effects.get("reflection_occlusion", False) and plan.occlusion_rays:
        near = footprint < OCCLUSION_RAY_MAX_FOOTPRINT_CELLS * psurf.cell_m
        if np.any(near):
            sl_near = type(slopes)(*(None if a is None else a[near] for a in slopes))
            n, _, r = mean_facet(dh[near], sl_near)
            start = p[near] + 1e-3 * n
            sec = intersect_march(start, r, psurf, pixel_angle_rad=0.0, max_steps=96)
            # Fade the traced (binary) result out towards the footprint limit,
            # where the statistical Smith term takes over without a seam.
            fade = np.clip(2.0 - 2.0 * footprint[near]
                           / (OCCLUSION_RAY_MAX_FOOTPRINT_CELLS * psurf.cell_m), 0.0, 1.0)
            occluded = np.zeros(dh.shape[0])
            occluded[np.nonzero(near)[0]] = sec.hit * fade
            stats["rays_occlusion"] += int(near.sum())
    return _SeaTerms(dh, p, footprint, slopes, occluded)


def _shade_hits(effects, lighting, d, hit, sea: _SeaTerms, pix, seabed=None,
                origin=None) -> FloatArray:
    """XYZ radiance of rays ``d``: the sky where ``hit`` is False, else the sea (``sea``,
    the rows of the rays that hit, in order)."""
    rad = np.empty((d.shape[0], 3))
    sky = ~hit
    if np.any(sky):
        rad[sky] = shade_sky(lighting, d[sky], xyz=True, origin=origin)
    idx = np.nonzero(hit)[0]
    if idx.size:
        rad[idx] = shade_sea(lighting, sea.d, sea.slopes, glint_on=effects.get("glint", True),
                             bottom_on=effects.get("bottom", True),
                             foam_on=effects.get("foam", True),
                             occlusion_on=effects.get("reflection_occlusion", False),
                             occluded=sea.occluded, xyz=True, seabed=seabed,
                             position=sea.position, footprint_m=sea.footprint_m,
                             pixel_angle_rad=pix)
    return rad
