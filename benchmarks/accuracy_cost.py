"""What accuracy costs in time: every accuracy knob, error in its own unit against seconds.

Knobs (issue 7, DESIGN.md "Accuracy costs time"):

* FFT grid size N and patch size L: error of the grid's Hs [m] and mean-square slope
  [unitless] against the continuous spectrum, vs the time to synthesise one frame.
* Spectral samples: CIEDE2000 of rendered presets against an 81-sample reference.
* Fresnel full vs Schlick: reflectance error vs the time to evaluate it.
* Intersection method: plane, height-field marching with each step bound (max_steps),
  mesh (the reference): hit-point error [m] on the primary rays, and CIEDE2000 of the
  rendered image against the mesh-rendered one.
* Samples per pixel: CIEDE2000 against a 64-spp reference (noise and aliasing).
* Water turbidity method: interpolation vs the paper's chromaticity route (CIEDE2000 of
  the per-metre transmittance, and the time to make Kd(lambda)).
* Whole frame (issue 12): candidate quality settings (intersection, spectral samples,
  samples per pixel, traced occlusion rays) and the renderer's presets draft / balanced /
  reference (``QUALITY_SETTINGS``), each rendered as a whole frame at a size where their
  costs differ (the ocean preset at 960x540, the default render size, and two more
  scenes at 480x270), against 81 wavelengths and 64 samples per pixel. The presets are
  chosen from this front.

Times are CPU seconds of this process and of the tile workers it forked and waited for
(:func:`_results.cpu_seconds`): the machine is shared, and other jobs' load inflates wall
time far more than the work done here. Each setting is timed over several repeats; the
tables give the median, the minimum and the interquartile range (IQR) of the repeats.
Renders are timed round-robin (one repeat of every setting, then the next), after an
untimed warm-up round that fills the renderer's surface and lighting caches, so that
the load of other jobs, which drifts over minutes, falls on every setting alike.

Pareto front, with the timing spread: setting B is on the front only when it is faster
than every setting A at least as accurate as B (error_A <= error_B) by more than their
combined spread, median_A - median_B > IQR_A + IQR_B. B is *dominated* when such an A is
faster by more than the combined spread, and *tied* when neither is true (B is not
measurably faster than a setting at least as accurate: its place on the front would rest
on timing noise).

Usage::

    .venv/bin/python benchmarks/accuracy_cost.py                  # tables only
    .venv/bin/python benchmarks/accuracy_cost.py --plot /tmp/a.png  # + the plot there
    .venv/bin/python benchmarks/accuracy_cost.py --record   # RESULTS.md, the plot, README lines
    .venv/bin/python benchmarks/accuracy_cost.py --only quality     # one knob
    .venv/bin/python benchmarks/accuracy_cost.py --record --only in_water_model  # its table

Without ``--record`` nothing tracked is written (``make bench`` does not record).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import datetime as _dt
import functools
import os
import platform
import sys
import time
from pathlib import Path
from typing import Callable, NamedTuple

import numpy as np
from _results import cpu_seconds, machine_summary, record_section, section_markers

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "RESULTS.md"
README = HERE.parent / "README.md"
PLOT = HERE / "accuracy_cost.png"
BEGIN, END = section_markers("accuracy_cost")
#: The README's block of what each preset buys (written from the same run with --record).
README_SECTION = "accuracy_presets"

#: Per-knob renders: large enough that per-pixel work outweighs the planner's fixed
#: probes (about 0.1 s), small enough for the whole study to take about 10 minutes.
IMAGE_W, IMAGE_H = 480, 270
RENDER_PRESETS = ("ocean", "tropical", "coastal")
#: The mesh reference of the intersection knob costs about 0.1 ms per ray: a small view.
MESH_W, MESH_H = 192, 108
#: Whole frames: the ocean preset at the default render size, the others at IMAGE_W x IMAGE_H.
FRAME_SIZES = {"ocean": (960, 540), "tropical": (IMAGE_W, IMAGE_H), "coastal": (IMAGE_W, IMAGE_H)}
#: The high-accuracy render the whole frames are compared with.
FRAME_REFERENCE = {"intersection": "march", "wavelengths": 81, "spp": 64, "occlusion_rays": True}
#: Timed repeats of each setting (after the warm-up round).
REPEATS = 5
FRAME_REPEATS = 4


class Timing(NamedTuple):
    """CPU seconds of the repeats of one setting. [s]"""

    median: float
    minimum: float
    q25: float
    q75: float
    maximum: float
    n: int

    @classmethod
    def of(cls, samples) -> "Timing":
        x = np.asarray(samples, dtype=float)
        q25, med, q75 = np.percentile(x, [25.0, 50.0, 75.0])
        return cls(float(med), float(x.min()), float(q25), float(q75), float(x.max()), x.size)

    @property
    def spread(self) -> float:
        """The interquartile range of the repeats. [s]"""
        return self.q75 - self.q25


class Row(NamedTuple):
    knob: str
    setting: str
    error: float
    time: Timing
    note: str = ""
    #: The scene (preset) a row measures, for knobs measured on several scenes in one table:
    #: the front is taken within each scene (rows of different scenes do not compete).
    scene: str = ""

    @property
    def seconds(self) -> float:
        """The median CPU time. [s]"""
        return self.time.median


def timed(func: Callable[[], object], repeats: int = REPEATS) -> tuple[Timing, object]:
    """CPU seconds of ``repeats`` calls of ``func`` (:func:`_results.cpu_seconds`).

    CPU time rather than wall time: the machine is shared, and another job's load
    inflates wall time but not (much) the work this process does. Multi-threaded FFTs
    count every thread's time. Calls shorter than 20 ms are repeated up to 30 times.
    """
    samples, out = [], None
    while len(samples) < repeats or (np.median(samples) < 0.02 and len(samples) < 30):
        t0 = cpu_seconds()
        out = func()
        samples.append(cpu_seconds() - t0)
    return Timing.of(samples), out


def timed_round_robin(funcs: dict[str, Callable[[], object]], repeats: int = REPEATS,
                      ) -> dict[str, tuple[Timing, object]]:
    """Time each of ``funcs`` ``repeats`` times, one call of each in turn, after one
    untimed warm-up round (which fills the renderer's caches). The load of other jobs
    drifts over minutes; taking turns spreads it over every setting alike."""
    out = {k: f() for k, f in funcs.items()}
    samples: dict[str, list[float]] = {k: [] for k in funcs}
    for _ in range(repeats):
        for k, f in funcs.items():
            t0 = cpu_seconds()
            out[k] = f()
            samples[k].append(cpu_seconds() - t0)
    return {k: (Timing.of(samples[k]), out[k]) for k in funcs}


FRONT, TIED, DOMINATED = "yes", "tied", "dominated"


def front_status(rows: list[Row]) -> list[tuple[str, Row | None]]:
    """Each row's place with the timing spread: (FRONT | TIED | DOMINATED, the row that
    ties or dominates it). The rule (module docstring): B is on the front only when it is
    faster than every row *of the same scene* (:attr:`Row.scene`) at least as accurate by
    more than their combined IQR."""
    status = {}
    for scene in dict.fromkeys(r.scene for r in rows):
        sub = [r for r in rows if r.scene == scene]
        status.update(zip(map(id, sub), _front_status_one_scene(sub)))
    return [status[id(r)] for r in rows]


def _front_status_one_scene(rows: list[Row]) -> list[tuple[str, Row | None]]:
    out = []
    for b in rows:
        better = [a for a in rows if a is not b and (a.error < b.error or (
            a.error == b.error and a.seconds < b.seconds))]
        dom = [a for a in better
               if b.seconds - a.seconds > a.time.spread + b.time.spread]
        tie = [a for a in better
               if a.seconds - b.seconds <= a.time.spread + b.time.spread]
        if dom:
            out.append((DOMINATED, min(dom, key=lambda a: (a.seconds, a.error))))
        elif tie:
            out.append((TIED, min(tie, key=lambda a: (a.error, a.seconds))))
        else:
            out.append((FRONT, None))
    return out


def pareto(rows: list[Row]) -> list[Row]:
    """The rows on the front (:func:`front_status`), fastest first (rows of one scene)."""
    front = [r for r, (st, _) in zip(rows, front_status(rows)) if st == FRONT]
    return sorted(front, key=lambda r: (r.seconds, r.error))


def status_text(status: tuple[str, Row | None]) -> str:
    st, by = status
    if st == FRONT:
        return "yes"
    return f"{st} ({by.setting})" if by is not None else st


# ----------------------------------------------------------------------------- colour
def _lab_pair(xyz_test: np.ndarray, xyz_ref: np.ndarray):
    """CIE Lab of two renders of one scene, displayed with the *reference's* exposure.

    Both images go through the renderer's display pipeline (exposure by the reference
    frame's automatic key, then its tone map) so the difference is what a viewer sees.
    """
    import colour

    from marineopt.spectral import auto_key, xyz_to_display_srgb

    key = auto_key(np.asarray(xyz_ref, dtype=float)[..., 1])
    labs = []
    for xyz in (xyz_test, xyz_ref):
        rgb = xyz_to_display_srgb(np.asarray(xyz, dtype=float), key=key)
        labs.append(colour.XYZ_to_Lab(colour.sRGB_to_XYZ(np.clip(rgb, 0.0, 1.0))))
    return labs


def delta_e_p99(xyz_test: np.ndarray, xyz_ref: np.ndarray) -> tuple[float, float]:
    """(99th percentile, median) of the per-pixel CIEDE2000 between two renders."""
    import colour

    a, b = _lab_pair(xyz_test, xyz_ref)
    de = colour.delta_E(a, b, method="CIE 2000")
    return float(np.percentile(de, 99)), float(np.median(de))


# ----------------------------------------------------------------------------- render
@functools.lru_cache(maxsize=None)
def _preset(name: str):
    """A preset read once per run, so a preset file edited during the run changes nothing."""
    from marineopt.render.scene import preset

    return preset(name)


def _scene(name: str, **render):
    r = {"width": IMAGE_W, "height": IMAGE_H}
    r.update(render)
    if r.get("spp") == 1:  # else the planner multisamples when edges are in view
        r["effects"] = {"multisampling": "off"}
    return _preset(name).replace(render=r)


def _render_once(scene):
    """One render of ``scene`` (untimed): its RenderResult."""
    from marineopt.render.renderer import render_scene

    return render_scene(scene)


def _render_timed(scenes: dict[str, object], repeats: int = REPEATS,
                  around: Callable[[str], contextlib.AbstractContextManager] | None = None):
    """Render each of ``scenes`` round-robin (:func:`timed_round_robin`): label ->
    (Timing, RenderResult). ``around(label)``, if given, is entered around each render
    (to patch a setting the scene cannot carry)."""
    from marineopt.render.renderer import render_scene

    def job(label, scene):
        def run():
            with (around(label) if around else contextlib.nullcontext()):
                return render_scene(scene)
        return run

    return timed_round_robin({k: job(k, sc) for k, sc in scenes.items()}, repeats)


# ----------------------------------------------------------------------------- knobs
def knob_grid() -> list[Row]:
    """FFT grid: N and L against Hs and mean-square slope of the continuous spectrum."""
    from marineopt.waves.spectrum import jonswap_hasselmann1973, jonswap_parameters_hasselmann1973
    from marineopt.waves.spreading import spreading_cos2s_mitsuyasu1975
    from marineopt.waves.synthesis import WaveField, choose_grid

    u, fetch = 10.0, 100e3
    wp = float(jonswap_parameters_hasselmann1973(u, fetch).omega_p_rad_s)
    spec = functools.partial(jonswap_hasselmann1973, wind_speed_10m=u, fetch_m=fetch)
    spread = functools.partial(spreading_cos2s_mitsuyasu1975, omega_p=wp, wind_speed_10m=u)
    lam_p = choose_grid(spec, resolution=64).peak_wavelength_m
    # References. Hs: the whole continuous spectrum (4 sqrt(m0)). Mean-square slope: the
    # continuous spectrum up to the finest band tested here (the grid corner sqrt(2) pi N / L
    # of N = 1024 over 2 peak wavelengths), so every grid's error is the slope it misses.
    finest = WaveField.from_spectrum(spec, spread, size_m=2.0 * lam_p, resolution=1024, seed=1)
    mss_ref = finest.mss_spectrum
    rows_hs, rows_mss = [], []
    for n in (32, 64, 128, 256, 512, 1024):
        for n_peaks in (2.0, 4.0, 8.0, 16.0):
            size = n_peaks * lam_p

            def frame():
                f = WaveField.from_spectrum(spec, spread, size_m=size, resolution=n, seed=1)
                f.sample(3.0, choppiness=1.0, jacobian=False)
                return f

            t, f = timed(frame, 5 if n <= 256 else 3)
            hs_ref = 4.0 * np.sqrt(f.m0_spectrum_m2)
            setting = f"N={n}, L={n_peaks:g} lp"
            rows_hs.append(Row("grid: Hs", setting,
                               abs(4.0 * np.sqrt(f.variance_expected_m2) - hs_ref), t,
                               f"L = {size:.0f} m"))
            rows_mss.append(Row("grid: mss", setting, abs(f.mss_expected - mss_ref), t,
                                f"L = {size:.0f} m"))
    return rows_hs + rows_mss


def knob_wavelengths() -> list[Row]:
    """Spectral samples: p99 CIEDE2000 over the presets against 81 samples."""
    settings = (3, 4, 6, 8, 12, 16, 24, 41)
    times: dict[int, list[Timing]] = {n: [] for n in settings}
    p99 = {n: 0.0 for n in settings}
    med = {n: 0.0 for n in settings}
    for p in RENDER_PRESETS:  # reference, then the settings round-robin, one preset at a time
        ref = _render_once(_scene(p, wavelengths=81, spp=1, intersection="march")).xyz
        res = _render_timed({str(n): _scene(p, wavelengths=n, spp=1, intersection="march")
                             for n in settings})
        for n in settings:
            t, r = res[str(n)]
            e99, e50 = delta_e_p99(r.xyz, ref)
            times[n].append(t)
            p99[n] = max(p99[n], e99)
            med[n] = max(med[n], e50)
    return [Row("spectral samples", f"{n}", p99[n], _sum_timings(times[n]),
                f"median dE {med[n]:.2f}; time summed over {'+'.join(RENDER_PRESETS)}")
            for n in settings]


def _sum_timings(ts: list[Timing]) -> Timing:
    """Several scenes' timings of one setting added up (quantiles added: an upper bound
    of the sum's spread)."""
    return Timing(*(sum(getattr(t, f) for t in ts) for f in Timing._fields[:5]),
                  min(t.n for t in ts))


def knob_fresnel() -> list[Row]:
    """Full Fresnel vs Schlick: reflectance error over cosines, evaluation time."""
    from marineopt.constants import N_AIR, N_WATER
    from marineopt.optics.fresnel import fresnel_dielectric, fresnel_schlick

    cos = np.random.default_rng(0).random(2_000_000)
    t_full, full = timed(lambda: fresnel_dielectric(cos, N_AIR, N_WATER).r, 7)
    t_s, sch = timed(lambda: fresnel_schlick(cos, N_AIR, N_WATER), 7)
    err = np.abs(sch - full)
    cos_w = np.random.default_rng(1).random(2_000_000)
    t_fw, full_w = timed(lambda: fresnel_dielectric(cos_w, N_WATER, N_AIR).r, 7)
    t_sw, sch_w = timed(lambda: fresnel_schlick(cos_w, N_WATER, N_AIR), 7)
    err_w = np.abs(sch_w - full_w)
    return [
        Row("Fresnel air->water", "full", 0.0, t_full, "reference; 2e6 cosines"),
        Row("Fresnel air->water", "Schlick", float(err.max()), t_s,
            f"mean |dR| {err.mean():.4f}"),
        Row("Fresnel water->air", "full", 0.0, t_fw, "reference; 2e6 cosines"),
        Row("Fresnel water->air", "Schlick", float(err_w.max()), t_sw,
            f"mean |dR| {err_w.mean():.4f}"),
    ]


def knob_fresnel_render() -> list[Row]:
    """Schlick substituted for the renderer's full Fresnel: the image error it makes.

    The renderer has no Schlick option, so ``marineopt.render.shade.fresnel_dielectric``
    is wrapped for this measurement: r (and t = 1 - r) from Schlick, the refracted
    direction still from Snell. The wrapper computes both, so only the *error* of this
    row is meaningful; what Schlick saves in time is the function-level Fresnel rows.
    """
    import marineopt.render.shade as shade
    from marineopt.optics.fresnel import fresnel_schlick

    full_fn = shade.fresnel_dielectric

    def schlick_fn(cos_theta_i, n1, n2):
        full = full_fn(cos_theta_i, n1, n2)
        r = np.broadcast_to(fresnel_schlick(cos_theta_i, n1, n2), np.shape(full.r))
        return full._replace(r=r, rs=r, rp=r, t=1.0 - r)

    @contextlib.contextmanager
    def fresnel(label):
        shade.fresnel_dielectric = schlick_fn if label == "Schlick" else full_fn
        try:
            yield
        finally:
            shade.fresnel_dielectric = full_fn

    rows = []
    for p in ("ocean", "coastal"):
        scene = _scene(p, wavelengths=16, spp=1, intersection="march")
        res = _render_timed({"full": scene, "Schlick": scene}, 3, around=fresnel)
        (t_full, ref), (t_s, sch) = res["full"], res["Schlick"]
        p99, med = delta_e_p99(sch.xyz, ref.xyz)
        rows.append(Row("Fresnel in the render", f"Schlick, {p}", p99, t_s,
                        f"median dE {med:.2f}; time not meaningful (wrapper computes both)",
                        scene=p))
        rows.append(Row("Fresnel in the render", f"full, {p}", 0.0, t_full, "reference",
                        scene=p))
    return rows


def _close_view_scene():
    """A view the mesh reference can afford: looking down at nearby waves."""
    s = _preset("ocean")
    return s.replace(camera={"height_m": 6.0, "pitch_deg": -40.0, "fov_deg": 40.0,
                             "yaw_deg": 180.0},
                     render={"width": MESH_W, "height": MESH_H, "wavelengths": 16, "spp": 1,
                             "effects": {"multisampling": "off"}})


def knob_intersection() -> list[Row]:
    """Primary-ray hit points against the mesh, and rendered images against the mesh's."""
    from marineopt.render.camera import camera_for_scene
    from marineopt.render.intersect import intersect_march, intersect_mesh, intersect_plane
    from marineopt.render.plan import plan_scene
    from marineopt.render.surface import periodic_surface, surface_for_scene

    scene = _close_view_scene()
    surf = surface_for_scene(scene, plan=plan_scene(scene))
    psurf = periodic_surface(scene, surf)
    cam = camera_for_scene(scene)
    jj, ii = np.mgrid[0:cam.height, 0:cam.width]
    d = cam.ray_directions(ii.ravel() + 0.5, jj.ravel() + 0.5)
    o = np.asarray(cam.position, dtype=float)
    t_mesh, ref = timed(lambda: intersect_mesh(o, d, psurf), 1)
    rows = []

    def hit_error(h):
        both = h.hit & ref.hit
        miss = int(np.count_nonzero(h.hit != ref.hit))
        if not both.any():
            return np.inf, miss
        dist = np.linalg.norm(h.position[both] - ref.position[both], axis=-1)
        return float(np.percentile(dist, 99)), miss

    t, h = timed(lambda: intersect_plane(o, d, psurf))
    e, miss = hit_error(h)
    rows.append(Row("intersection: hit point", "plane", e, t, f"{miss} rays disagree on hit"))
    for max_steps in (1, 2, 4, 256):
        t, h = timed(lambda: intersect_march(o, d, psurf, pixel_angle_rad=cam.pixel_angle_rad,
                                             max_steps=max_steps))
        e, miss = hit_error(h)
        rows.append(Row("intersection: hit point", f"march, max_steps={max_steps}", e, t,
                        f"{miss} rays disagree on hit"))
    rows.append(Row("intersection: hit point", "mesh", 0.0, t_mesh, "reference"))
    # The step bound matters for grazing rays: the ocean preset's own view (to the horizon),
    # where the mesh is unaffordable; reference: marching with 4096 steps.
    far = _scene("ocean", wavelengths=16, spp=1)
    fsurf = periodic_surface(far, surface_for_scene(far, plan=plan_scene(far)))
    fcam = camera_for_scene(far)
    jj, ii = np.mgrid[0:fcam.height, 0:fcam.width]
    fd = fcam.ray_directions(ii.ravel() + 0.5, jj.ravel() + 0.5)
    fo = np.asarray(fcam.position, dtype=float)
    fref = intersect_march(fo, fd, fsurf, pixel_angle_rad=fcam.pixel_angle_rad, max_steps=4096)
    for max_steps in (1, 2, 3, 4, 6, 8, 64):
        t, h = timed(lambda: intersect_march(fo, fd, fsurf,
                                             pixel_angle_rad=fcam.pixel_angle_rad,
                                             max_steps=max_steps))
        both = h.hit & fref.hit
        dist = np.linalg.norm(h.position[both] - fref.position[both], axis=-1)
        # distance relative to the range along the ray (far hits are far away)
        rng = np.linalg.norm(fref.position[both] - fo, axis=-1)
        rows.append(Row("intersection: far-view step bound", f"march, max_steps={max_steps}",
                        float(np.percentile(dist / rng, 99)), t,
                        f"{int(np.count_nonzero(h.hit != fref.hit))} rays disagree on hit; "
                        f"steps used {h.steps}"))
    # Whole renders, same scene: the pixel error the method makes.
    t_ref, mesh_img = timed(lambda: _render_once(scene.replace(render={"intersection": "mesh"})),
                            1)
    res = _render_timed({m: scene.replace(render={"intersection": m}) for m in ("plane", "march")})
    for method, (t, r) in res.items():
        p99, med = delta_e_p99(r.xyz, mesh_img.xyz)
        rows.append(Row("intersection: image", method, p99, t, f"median dE {med:.2f}"))
    rows.append(Row("intersection: image", "mesh", 0.0, t_ref, "reference (1 run)"))
    return rows


def knob_march_slack() -> list[Row]:
    """The march's step slack (``intersect.STEP_SLACK_CELLS``, the part of each step not
    proven clear of the surface): the ocean preset's image at IMAGE_W x IMAGE_H,
    16 wavelengths, 4 spp, against a slack of 1/16 cell."""
    import marineopt.render.intersect as isect

    scene = _scene("ocean", wavelengths=16, spp=4, intersection="march")
    keep = isect.STEP_SLACK_CELLS
    slacks = (0.0625, 0.125, 0.25, 0.4, 0.6, 1.0)

    @contextlib.contextmanager
    def slack(label):
        isect.STEP_SLACK_CELLS = float(label)
        try:
            yield
        finally:
            isect.STEP_SLACK_CELLS = keep

    res = _render_timed({f"{v:g}": scene for v in slacks}, around=slack)
    ref = res[f"{slacks[0]:g}"][1].xyz
    rows = []
    for v in slacks:
        t, r = res[f"{v:g}"]
        p99, med = delta_e_p99(r.xyz, ref)
        note = "reference" if v == slacks[0] else f"median dE {med:.2f}"
        rows.append(Row("march step slack", f"{v:g} cell", 0.0 if v == slacks[0] else p99, t,
                        note + ("; the renderer's" if v == keep else "")))
    return rows


def knob_spp() -> list[Row]:
    """Samples per pixel: p99 CIEDE2000 against 64 spp (ocean preset)."""
    base = dict(wavelengths=16, intersection="march")
    ref = _render_once(_scene("ocean", spp=64, **base)).xyz
    res = _render_timed({str(n): _scene("ocean", spp=n, **base) for n in (1, 2, 4, 9, 16)})
    rows = []
    for n, (t, r) in res.items():
        p99, med = delta_e_p99(r.xyz, ref)
        rows.append(Row("samples per pixel", n, p99, t, f"median dE {med:.2f}"))
    return rows


def knob_turbidity() -> list[Row]:
    """Water turbidity route: chromaticity vs interpolation (the tabulated reference)."""
    from marineopt.water import jerlov

    wl = np.arange(400.0, 701.0, 5.0)
    rows = []
    t_values = (0.0, 0.5, 1.0)
    t_int = timed(lambda: jerlov.kd_turbidity(0.5, wl))[0]
    rows.append(Row("turbidity method", "interpolate", 0.0, t_int, "reference; t = 0.5"))
    # The chromaticity route recovers a spectrum per t (an optimisation, cached
    # afterwards): time the first call at each t, then the cached call.
    t_chroma = Timing.of([
        timed(lambda: jerlov.kd_turbidity(t, wl, method="chromaticity"), 1)[0].median
        for t in t_values])
    t_cached = timed(lambda: jerlov.kd_turbidity(0.5, wl, method="chromaticity"))[0]
    de = [jerlov.compare_turbidity_methods(t).delta_e_2000 for t in t_values]
    rows.append(Row("turbidity method", "chromaticity (first call for a t)", float(max(de)),
                    t_chroma, "one call at each t = 0, 0.5, 1; dE00 of exp(-Kd) at those t: "
                    + ", ".join(f"{v:.1f}" for v in de)))
    rows.append(Row("turbidity method", "chromaticity (cached t)", float(max(de)), t_cached,
                    "same spectrum from the cache; t = 0.5"))
    return rows


#: Candidate whole-frame settings, as QUALITY_SETTINGS entries: (intersection method,
#: wavelength samples, samples per pixel, traced occlusion rays).
FRAME_CANDIDATES = (
    ("plane", 8, 1, False), ("plane", 16, 1, False),
    ("march", 8, 1, False), ("march", 16, 1, False), ("march", 24, 1, False),
    ("march", 41, 1, False),
    ("march", 8, 4, False), ("march", 16, 4, False), ("march", 24, 4, False),
    ("march", 41, 4, False), ("march", 24, 4, True), ("march", 41, 4, True),
    ("march", 24, 9, True), ("march", 41, 9, True), ("march", 41, 16, True),
)

#: Which whole-frame row each quality preset rendered as (filled by knob_quality).
_FRAME_MARKS: dict[str, dict[str, str]] = {}


def _frame_label(intersection: str, wavelengths: int, spp: int, occlusion_rays: bool) -> str:
    return (f"{intersection}, {wavelengths} wl, {spp} spp"
            + (", occlusion rays" if occlusion_rays else ""))


@contextlib.contextmanager
def _quality_as(settings: dict | None):
    """``QUALITY_SETTINGS["balanced"]`` temporarily replaced by ``settings`` (None: as is)."""
    from marineopt.render.plan import QUALITY_SETTINGS

    keep = QUALITY_SETTINGS["balanced"]
    if settings is not None:
        QUALITY_SETTINGS["balanced"] = settings
    try:
        yield
    finally:
        QUALITY_SETTINGS["balanced"] = keep


def knob_quality() -> list[Row]:
    """Whole frames: candidate quality settings and the renderer's presets against a
    high-accuracy render (FRAME_REFERENCE), per scene at FRAME_SIZES.

    A candidate is rendered at quality ``balanced`` with that entry of QUALITY_SETTINGS
    replaced by the candidate and its samples per pixel set by the scene (so the planner
    does not change them). Each preset is first planned as it ships: when its plan (method,
    wavelengths, samples per pixel, occlusion rays) is a candidate's, that candidate's row
    is the preset's; otherwise the preset is rendered as a row of its own.
    """
    from marineopt.render.plan import QUALITY_SETTINGS, plan_scene

    rows: list[Row] = []
    _FRAME_MARKS.clear()
    for p, (w, h) in FRAME_SIZES.items():
        group = f"whole frame: {p} {w}x{h}"
        size = {"width": w, "height": h}
        settings: dict[str, dict | None] = {}
        scenes = {}
        for m, wl, spp, occ in FRAME_CANDIDATES:
            label = _frame_label(m, wl, spp, occ)
            settings[label] = {"intersection": m, "wavelengths": wl, "spp": spp,
                               "occlusion_rays": occ}
            scenes[label] = _preset(p).replace(render={**size, "quality": "balanced",
                                                       "spp": spp})
        marks: dict[str, str] = {}
        for q in QUALITY_SETTINGS:
            scene = _preset(p).replace(render={**size, "quality": q})
            plan = plan_scene(scene)
            label = _frame_label(plan.intersection, plan.wavelengths, plan.spp,
                                 plan.occlusion_rays)
            if label not in scenes:
                label = f"{q} as shipped: {label}"
                settings[label], scenes[label] = None, scene
            marks[label] = f"{marks[label]}/{q}" if label in marks else q
        _FRAME_MARKS[group] = marks
        ref_scene = _preset(p).replace(render={**size, "quality": "balanced",
                                               "spp": FRAME_REFERENCE["spp"]})
        with _quality_as(dict(FRAME_REFERENCE)):
            t_ref, ref = timed(lambda: _render_once(ref_scene), 1)
        res = _render_timed(scenes, FRAME_REPEATS, around=lambda k: _quality_as(settings[k]))
        for label, (t, r) in res.items():
            p99, med = delta_e_p99(r.xyz, ref.xyz)
            rows.append(Row(group, label, p99, t, f"median dE {med:.2f}"))
        rows.append(Row(group, _frame_label(**FRAME_REFERENCE), 0.0, t_ref,
                        "reference (1 run)"))
        print(f"   ({group} done)", flush=True)
    return rows


def knob_in_water_model() -> list[Row]:
    """In-water model: the paper's eq. (6)-(7) against the RTE table (``water.transport``).

    Reference: the ``"rte"`` render (the shipped table of CDISORT solutions,
    marineopt.water.rte_table; the reference solver itself is not run here). Error: p99
    CIEDE2000 of the ``"paper"`` render against it, shown with the RTE frame's exposure;
    seconds: CPU per frame of each (the table is loaded once, like the surface).
    """
    rows = []
    for p in RENDER_PRESETS:
        base = _scene(p, spp=1)
        scenes = {t: base.replace(water=dataclasses.replace(base.water, transport=t))
                  for t in ("rte", "paper")}
        res = _render_timed(scenes, REPEATS)
        (t_rte, ref), (t_pap, got) = res["rte"], res["paper"]
        p99, med = delta_e_p99(got.xyz, ref.xyz)
        rows.append(Row("in-water model", f"rte ({p})", 0.0, t_rte, "reference: the RTE table",
                        scene=p))
        rows.append(Row("in-water model", f"paper ({p})", p99, t_pap,
                        f"median dE {med:.2f} vs the rte render", scene=p))
    return rows


#: Caustic map resolutions measured (bins per side of the surface patch) and the reference.
CAUSTIC_RESOLUTIONS = (64, 128, 256, 512)
CAUSTIC_REFERENCE = 1024


@contextlib.contextmanager
def _caustic_resolution(n: int):
    """The renderer's caustic map resolution temporarily ``n``, its map cache emptied first
    so that each timed frame computes its map (as a new frame of a sequence does)."""
    from marineopt.render import seabed

    keep = seabed.CAUSTIC_MAP_RESOLUTION
    seabed.CAUSTIC_MAP_RESOLUTION = n
    seabed._CAUSTIC_CACHE.clear()
    try:
        yield
    finally:
        seabed.CAUSTIC_MAP_RESOLUTION = keep


def knob_caustic_map() -> list[Row]:
    """Caustic map resolution (bins per side of the surface patch) on the tropical preset.

    Error: p99 CIEDE2000 against the render at :data:`CAUSTIC_REFERENCE` bins; seconds: CPU
    per whole frame, the map recomputed in each (its cache cleared), as a sequence's frame
    would.
    """
    base = _scene("tropical", spp=1)
    labels = {f"{n} bins": n for n in CAUSTIC_RESOLUTIONS}
    with _caustic_resolution(CAUSTIC_REFERENCE):
        t_ref, ref = timed(lambda: _render_once(base), 1)
    res = _render_timed({k: base for k in labels}, REPEATS,
                        around=lambda k: _caustic_resolution(labels[k]))
    rows = [Row("caustic map", f"{CAUSTIC_REFERENCE} bins", 0.0, t_ref, "reference (1 run)")]
    for label, (t, r) in res.items():
        p99, med = delta_e_p99(r.xyz, ref.xyz)
        rows.append(Row("caustic map", label, p99, t, f"median dE {med:.2f}"))
    return rows


#: The cloudy view of the cloud knob: the ocean preset with 0.4 of the sky under the
#: procedural layer, looking 5 deg up so the sky fills half the frame.
CLOUD_VIEW = {"clouds": {"coverage": 0.4, "seed": 3}, "camera": {"pitch_deg": 5.0}}
#: Cloud ray-march steps compared, and the reference.
CLOUD_STEPS, CLOUD_STEPS_REFERENCE = (4, 8, 16, 32, 64), 128
#: Glare kernel radii compared [deg], and the reference (Spencer et al.'s f2 tail falls as
#: 1/theta per ring: the light beyond 30 deg is a few per cent of the spread part).
GLARE_RADII_DEG, GLARE_RADIUS_REFERENCE_DEG = (1.0, 2.0, 5.0, 10.0), 30.0


def knob_cloud_march_steps() -> list[Row]:
    """Cloud ray-march steps (``clouds.march_steps``): p99 CIEDE2000 of the cloudy view
    against 128 steps; seconds: CPU per frame (2 repeats: a cloudy frame is slow)."""
    base = _scene("ocean", spp=1).replace(**CLOUD_VIEW)
    scenes = {str(n): base.replace(clouds={"march_steps": n})
              for n in (*CLOUD_STEPS, CLOUD_STEPS_REFERENCE)}
    res = _render_timed(scenes, 2)
    t_ref, ref = res[str(CLOUD_STEPS_REFERENCE)]
    rows = [Row("cloud march steps", f"{CLOUD_STEPS_REFERENCE} steps", 0.0, t_ref, "reference")]
    for n in CLOUD_STEPS:
        t, r = res[str(n)]
        p99, med = delta_e_p99(r.xyz, ref.xyz)
        rows.append(Row("cloud march steps", f"{n} steps", p99, t, f"median dE {med:.2f}"))
    return rows


def knob_glare_radius() -> list[Row]:
    """Glare kernel radius (``render.glare_radius_deg``): p99 CIEDE2000 of the ocean preset's
    frame after glare against a 30 deg kernel; seconds: CPU of the glare post-process alone
    (the frame is rendered once, without glare)."""
    from marineopt.render.camera import camera_for_scene
    from marineopt.render.glare import apply_glare, display_white_cd_m2

    scene = _scene("ocean", spp=1).replace(render={"effects": {"multisampling": "off",
                                                               "glare": "off"}})
    frame = _render_once(scene).xyz
    white = display_white_cd_m2(frame[..., 1], None)
    pix = float(np.degrees(camera_for_scene(scene).pixel_angle_rad))
    funcs = {r: (lambda r=r: apply_glare(frame, white, pix, radius_deg=r))
             for r in (*GLARE_RADII_DEG, GLARE_RADIUS_REFERENCE_DEG)}
    res = timed_round_robin(funcs, REPEATS)
    t_ref, ref = res[GLARE_RADIUS_REFERENCE_DEG]
    rows = [Row("glare kernel radius", f"{GLARE_RADIUS_REFERENCE_DEG:g} deg", 0.0, t_ref,
                "reference")]
    for r in GLARE_RADII_DEG:
        t, out = res[r]
        p99, med = delta_e_p99(out, ref)
        rows.append(Row("glare kernel radius", f"{r:g} deg", p99, t, f"median dE {med:.2f}"))
    p99, _ = delta_e_p99(frame, ref)
    rows.append(Row("glare kernel radius", "no glare", p99, Timing.of([0.0]),
                    "the frame without glare against the reference"))
    return rows


#: The near-field scene of the README's before/after images (2 m above a 7 m/s sea).
NEARFIELD_SCENE = HERE.parent / "docs" / "scenes" / "nearfield.toml"


def knob_cascades() -> list[Row]:
    """FFT cascades: count and resolution against the slope variance left unresolved.

    Error: Cox & Munk's (1954) total mean-square slope less what the cascades resolve
    (the statistical remainder the renderer adds to every footprint: 0 would be a
    fully resolved surface down to capillary waves). Seconds: CPU per frame of the
    near-field scene (``docs/scenes/nearfield.toml``) at the per-knob size, 1 spp, the
    cascades forced on so each row uses all of its cascades. A per-pixel Delta E
    against a reference is not meaningful here: each resolution draws a different
    random sea.
    """
    from marineopt.render.scene import load_scene
    from marineopt.render.surface import build_cascades
    from marineopt.waves.statistics import mean_square_slope_cox_munk1954

    base = load_scene(NEARFIELD_SCENE)
    base = base.replace(render={"width": IMAGE_W, "height": IMAGE_H, "spp": 1,
                                "effects": {"multisampling": "off"}})
    cm = float(mean_square_slope_cox_munk1954(base.wind.speed_m_s))
    settings = {"1 cascade": (1, 256)}
    for c in (2, 3):
        for n in (128, 256, 512):
            settings[f"{c} cascades, N={n}"] = (c, n)
    scenes, errors = {}, {}
    for label, (c, n) in settings.items():
        sc = base.replace(surface={"cascades": c, "cascade_resolution": n},
                          render={"effects": {"multisampling": "off",
                                              "cascades": "on" if c > 1 else "off"}})
        scenes[label] = sc
        errors[label] = max(cm - build_cascades(sc, c).mss_expected, 0.0)
    res = _render_timed(scenes, REPEATS)
    from marineopt.waves.cascades import cascade_sizes

    def finest(c, n):
        return 2.0 * cascade_sizes(base.surface.size_m, c)[-1] / (
            n if c > 1 else base.surface.resolution)

    return [Row("FFT cascades", label, errors[label], t,
                f"finest wave {finest(*settings[label]):.3g} m")
            for label, (t, _) in res.items()]


KNOBS: dict[str, tuple[Callable[[], list[Row]], str]] = {
    "grid": (knob_grid, "FFT grid size N and patch size L (one frame: height, slopes, "
                        "choppy displacement)"),
    "wavelengths": (knob_wavelengths, "spectral samples (presets "
                    + ", ".join(RENDER_PRESETS) + f", {IMAGE_W}x{IMAGE_H}, 1 spp)"),
    "fresnel": (knob_fresnel, "Fresnel: full vs Schlick (2e6 cosines)"),
    "fresnel_render": (knob_fresnel_render, f"Fresnel in the render (Schlick substituted, "
                                            f"{IMAGE_W}x{IMAGE_H})"),
    "intersection": (knob_intersection, f"intersection method (close view, {MESH_W}x{MESH_H})"),
    "march_slack": (knob_march_slack, f"march step slack (ocean, {IMAGE_W}x{IMAGE_H}, "
                                      "16 wl, 4 spp)"),
    "spp": (knob_spp, f"samples per pixel (ocean, {IMAGE_W}x{IMAGE_H}, 16 wl)"),
    "turbidity": (knob_turbidity, "water turbidity method (61 wavelengths 400-700 nm)"),
    "quality": (knob_quality, "whole frames: candidate settings and the quality presets ("
                + ", ".join(f"{p} {w}x{h}" for p, (w, h) in FRAME_SIZES.items()) + ")"),
    "in_water_model": (knob_in_water_model, f"in-water model paper vs rte ({IMAGE_W}x{IMAGE_H})"),
    "caustic_map": (knob_caustic_map, f"caustic map resolution (tropical, {IMAGE_W}x{IMAGE_H}, "
                                      "1 spp)"),
    "cloud_march_steps": (knob_cloud_march_steps, f"cloud ray-march steps (ocean with clouds, "
                                                  f"{IMAGE_W}x{IMAGE_H}, 1 spp)"),
    "glare_radius": (knob_glare_radius, f"glare kernel radius (ocean, {IMAGE_W}x{IMAGE_H})"),
    "cascades": (knob_cascades, f"FFT cascades: count and resolution (near field, "
                                f"{IMAGE_W}x{IMAGE_H}, 1 spp)"),
}

UNITS = {
    "grid: Hs": "|Hs_grid - Hs_spectrum| [m]",
    "grid: mss": "|mss_grid - mss_band| [unitless] (band: N=1024 over 2 lp)",
    "spectral samples": "p99 CIEDE2000 vs 81 samples (worst preset)",
    "Fresnel air->water": "max |R - R_full| [reflectance]",
    "Fresnel water->air": "max |R - R_full| [reflectance]",
    "Fresnel in the render": "p99 CIEDE2000 vs the full-Fresnel render",
    "intersection: hit point": "p99 hit-point distance to the mesh hit [m]",
    "intersection: image": "p99 CIEDE2000 vs the mesh render",
    "intersection: far-view step bound": "p99 hit distance / range vs 4096 steps",
    "march step slack": "p99 CIEDE2000 vs a slack of 1/16 cell",
    "samples per pixel": "p99 CIEDE2000 vs 64 spp",
    "turbidity method": "max CIEDE2000 of exp(-Kd) vs interpolation",
    "in-water model": "p99 CIEDE2000 vs the rte (RTE table) render",
    "caustic map": "p99 CIEDE2000 vs 1024 bins",
    "cloud march steps": "p99 CIEDE2000 vs 128 steps",
    "glare kernel radius": "p99 CIEDE2000 vs a 30 deg kernel",
    "FFT cascades": "Cox-Munk mss left unresolved (statistical) [unitless]",
}


def unit_of(group: str) -> str:
    """The error's unit of a knob group (the whole frames': against FRAME_REFERENCE)."""
    if group.startswith("whole frame"):
        return "p99 CIEDE2000 vs " + _frame_label(**FRAME_REFERENCE)
    return UNITS.get(group, "error")

#: Which setting of a render knob each quality preset uses (from QUALITY_SETTINGS).
def preset_marks() -> dict[str, dict[str, str]]:
    """knob -> {setting: the presets that use it}: the render knobs from QUALITY_SETTINGS,
    the whole frames from what each preset was planned as in this run."""
    try:
        from marineopt.render.intersect import STEP_SLACK_CELLS
        from marineopt.render.plan import AUTO_SPP, QUALITY_SETTINGS
    except ImportError:
        return {}
    marks: dict[str, dict[str, str]] = {"spectral samples": {}, "samples per pixel": {},
                                        "intersection: image": {}, "march step slack": {}}
    for q, s in QUALITY_SETTINGS.items():
        # a quality whose own spp is 1 gets the planner's multisampling (AUTO_SPP samples)
        # where sub-pixel detail is visible, as in these views; draft never does
        spp, spp_label = s["spp"], q
        if spp == 1 and q != "draft":
            spp, spp_label = AUTO_SPP, f"{q} (as planned)"
        uses = [("spectral samples", str(s["wavelengths"]), q),
                ("samples per pixel", str(spp), spp_label),
                ("intersection: image", str(s["intersection"]), q)]
        if s["intersection"] == "march":
            uses.append(("march step slack", f"{STEP_SLACK_CELLS:g} cell", q))
        for group, key, label in uses:
            have = marks[group].get(key)
            marks[group][key] = f"{have}/{label}" if have else label
    marks.update(_FRAME_MARKS)
    return marks


def _mark(marks: dict[str, dict[str, str]], r: Row) -> str:
    by = marks.get(r.knob, {})
    return by.get(r.setting) or ("" if r.knob.startswith("whole frame")
                                 else by.get(r.setting.split(",")[0], ""))


def _fmt(x: float) -> str:
    if not np.isfinite(x):
        return "-"
    if x == 0:
        return "0"
    return f"{x:.3g}"


def _time_text(t: Timing) -> str:
    return f"{t.median:.3g} s (min {t.minimum:.3g}, IQR {t.spread:.2g}, {t.n} runs)"


def preset_summary(rows: list[Row]) -> list[str]:
    """Where each quality preset's setting sits on each knob's front (with the spread)."""
    marks = preset_marks()
    lines = []
    groups = sorted(dict.fromkeys(r.knob for r in rows), key=lambda g: not g.startswith("whole"))
    for group in groups:
        sub = [r for r in rows if r.knob == group]
        status = dict(zip(map(id, sub), front_status(sub)))
        best = min(sub, key=lambda r: r.error)
        for r in sub:
            q = _mark(marks, r)
            if not q:
                continue
            where = status_text(status[id(r)])
            where = "on the front" if where == "yes" else where
            if group.startswith("whole frame"):
                lines.append(f"- {group}: **{q}** ({r.setting}): p99 dE00 {_fmt(r.error)} "
                             f"({r.note}) in {_time_text(r.time)}; {where}.")
            else:
                lines.append(f"- {group}: **{q}** uses {r.setting}: error {_fmt(r.error)} in "
                             f"{_time_text(r.time)}; {where} (most accurate measured: "
                             f"{best.setting}, {_fmt(best.error)} in {best.seconds:.3g} s).")
    return lines


#: knob group -> (name in KNOBS, load average (1 min) before and after, CPU s, wall s)
_KNOB_LOAD: dict[str, tuple[str, float, float, float, float]] = {}


def tables_markdown(rows: list[Row]) -> list[str]:
    marks = preset_marks()
    lines = []
    summary = preset_summary(rows)
    if summary:
        lines += ["Where the quality presets (`marineopt.render.plan.QUALITY_SETTINGS`) sit:", ""]
        lines += summary + [""]
    groups = sorted(dict.fromkeys(r.knob for r in rows), key=lambda g: not g.startswith("whole"))
    for group in groups:
        sub = [r for r in rows if r.knob == group]
        status = front_status(sub)
        t_lo, t_hi = min(r.seconds for r in sub), max(r.seconds for r in sub)
        load = ""
        if group in _KNOB_LOAD:
            name, l0, l1, cpu, wall = _KNOB_LOAD[group]
            load = (f" Load average (1 min) {l0:.2f} before and {l1:.2f} after this knob; "
                    f"the benchmark used {cpu:.0f} CPU s in {wall:.0f} s wall "
                    f"({cpu / wall:.2f} CPUs on average).")
        lines += [f"**{group}** — error: {unit_of(group)}. Median times span "
                  f"{t_lo:.3g}-{t_hi:.3g} s.{load}", "",
                  "| setting | error | CPU s (median) | min | IQR | runs | Pareto | preset "
                  "| note |",
                  "|:---|---:|---:|---:|---:|---:|:---|:---|:---|"]
        for r, st in zip(sub, status):
            lines.append(f"| {r.setting} | {_fmt(r.error)} | {r.time.median:.4g} | "
                         f"{r.time.minimum:.4g} | {r.time.spread:.2g} | {r.time.n} | "
                         f"{status_text(st)} | {_mark(marks, r)} | {r.note} |")
        lines.append("")
    return lines


def _place_labels(ax, labels: list[tuple[float, float, str, str]], fontsize: float = 6.0,
                 ) -> None:
    """Annotate points without overlapping labels: each label goes beside its point, or
    on the nearest line below or above that clears the labels already placed (a thin
    leader line then joins them). Positions are worked out in axes fractions from the
    final limits."""
    def frac(v, lim, log):
        f = np.log10 if log else (lambda a: a)
        return (f(v) - f(lim[0])) / (f(lim[1]) - f(lim[0]))

    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    xlog, ylog = ax.get_xscale() == "log", ax.get_yscale() == "log"
    bbox = ax.get_position()
    fig_w, fig_h = ax.figure.get_size_inches()
    h = 1.35 * fontsize / 72.0 / (bbox.height * fig_h)  # a line of text, axes fraction
    char_w = 0.55 * fontsize / 72.0 / (bbox.width * fig_w)
    placed: list[tuple[float, float, float]] = []  # (x0, x1, y)
    for x, y, text, colour in sorted(labels, key=lambda t: -t[1]):
        px, py = frac(x, xlim, xlog), frac(y, ylim, ylog)
        x0 = px + 0.012
        x1 = x0 + char_w * len(text)
        if x1 > 0.99:  # no room on the right: put it on the left of the point
            x0, x1 = px - 0.012 - char_w * len(text), px - 0.012
        # the nearest free line: beside the point, then one line below, one above, ...
        for k in range(80):
            ty = py + h * ((k + 1) // 2) * (-1 if k % 2 else 1)
            if 0.02 < ty < 0.98 and not any(a < x1 and x0 < b and abs(ty - yy) < h
                                             for a, b, yy in placed):
                break
        else:
            ty = py
        placed.append((x0, x1, ty))
        moved = abs(ty - py) > 0.5 * h
        ann = ax.annotate(text, (px, py), xycoords="axes fraction", xytext=(x0, ty),
                          textcoords="axes fraction", fontsize=fontsize, color=colour,
                          va="center",
                          arrowprops=dict(arrowstyle="-", lw=0.4, color="0.6") if moved else None)
        ann.set_in_layout(False)


def plot(rows: list[Row], path: Path) -> None:
    """Error against median CPU seconds per knob: whiskers min-max of the repeats, thick
    bars their IQR; the front with the spread rule; the presets' settings boxed."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter

    from marineopt._io import atomic_path

    groups = sorted(dict.fromkeys(r.knob for r in rows), key=lambda g: not g.startswith("whole"))
    ncols = 3
    nrows = int(np.ceil(len(groups) / ncols))
    fig = Figure(figsize=(5.6 * ncols, 4.4 * nrows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols)).ravel()
    marks = preset_marks()
    colours = {FRONT: "C3", TIED: "C1", DOMINATED: "C0"}
    for ax, g in zip(axes, groups):
        sub = [r for r in rows if r.knob == g]
        status = front_status(sub)
        floor = min([r.error for r in sub if r.error > 0] or [1e-6]) / 10.0
        err = np.array([max(r.error, floor) for r in sub])
        sec = np.array([r.seconds for r in sub])
        for r, e, st in zip(sub, err, status):
            c = colours[st[0]]
            ax.plot([r.time.minimum, r.time.maximum], [e, e], "-", color=c, lw=0.8, alpha=0.7)
            ax.plot([r.time.q25, r.time.q75], [e, e], "-", color=c, lw=3.0, alpha=0.7)
            ax.plot(r.seconds, e, "o", color=c, ms=4)
        ax.set_yscale("log")
        lo = min(r.time.minimum for r in sub)
        hi = max(r.time.maximum for r in sub)
        if hi > 3.0 * lo:
            ax.set_xscale("log")
            if hi > 10.0 * lo:  # several decades: major labels suffice
                ax.xaxis.set_minor_formatter(NullFormatter())
        else:  # a narrow range of times reads better on a linear axis
            ax.ticklabel_format(axis="x", style="plain", useOffset=False)
        for scene in dict.fromkeys(r.scene for r in sub):  # one front per scene
            front = pareto([r for r in sub if r.scene == scene])
            ax.step([r.seconds for r in front], [max(r.error, floor) for r in front],
                    where="post", color="C3", lw=1.0, ls="--")
        labels = []
        for r, e, s in zip(sub, err, sec):
            q = _mark(marks, r)
            label = r.setting if len(sub) <= 16 else ""  # the grid's 24: presets only
            if q:
                ax.plot(s, e, "s", mfc="none", mec="C2", ms=10, mew=1.5)
                label = f"{r.setting} [{q}]"
            if label:
                labels.append((s, e, label, "C2" if q else "0.2"))
        _place_labels(ax, labels)
        ax.set_title(g, fontsize=10)
        ax.set_xlabel("CPU seconds (dot: median; bars: IQR and min-max of the repeats)",
                      fontsize=7.5)
        ax.set_ylabel(unit_of(g), fontsize=7.5)
        ax.text(0.02, 0.02, "0 error drawn at the floor", transform=ax.transAxes, fontsize=6,
                color="0.5")
        handles = [matplotlib.lines.Line2D([], [], color=colours[k], marker="o", ls="-",
                                           label=f"{k}" if k != FRONT else "on the front")
                   for k in (FRONT, TIED, DOMINATED)]
        ax.legend(handles=handles, fontsize=6.5, loc="upper right")
    for ax in axes[len(groups):]:
        ax.set_axis_off()
    fig.suptitle("Accuracy against CPU time. On the front: faster than every setting at least "
                 "as accurate by more than the two IQRs; tied: not measurably faster; green "
                 "squares: the quality presets", fontsize=10)
    with atomic_path(path, overwrite=True) as tmp:
        fig.savefig(tmp, dpi=100, format="png")


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def record(rows: list[Row], loads: tuple[str, str], skipped: list[str], seconds_total: float,
           cpu_total: float, now: str) -> None:
    import scipy

    lines = [
        BEGIN,
        "## Accuracy against time (`benchmarks/accuracy_cost.py`)",
        "",
        "Each accuracy knob: error in its own unit against CPU seconds of the benchmark "
        "process and the tile workers it forked (all threads), same machine, same run. "
        "Each setting is timed over several runs (`runs`): the tables give the median, the "
        "minimum and the interquartile range (IQR); renders are timed round-robin after an "
        "untimed warm-up round, so that the other jobs' load (which drifts) falls on every "
        "setting alike. Plot: `benchmarks/accuracy_cost.png` (dot: median; thick bar: IQR; "
        "thin bar: min-max). CIEDE2000 is per pixel after the renderer's display pipeline "
        "with the reference frame's exposure. Per-knob renders are "
        f"{IMAGE_W}x{IMAGE_H} (the mesh reference {MESH_W}x{MESH_H}); whole frames "
        + ", ".join(f"{p} {w}x{h}" for p, (w, h) in FRAME_SIZES.items()) + ".",
        "",
        "**Pareto, with the timing spread.** A setting B is on the front (`yes`) only when "
        "it is faster than every setting A at least as accurate (error_A <= error_B) by more "
        "than their combined spread: median_A - median_B > IQR_A + IQR_B. B is `dominated` "
        "when some such A is faster than B by more than IQR_A + IQR_B, and `tied` otherwise "
        "(not measurably faster than a setting at least as accurate, so no reason to "
        "prefer it). The setting named in brackets is the one it is dominated by or tied with.",
        "",
        f"Date: {now}. nproc: {os.cpu_count()}. Load average (1, 5, 15 min) before the run: "
        f"{loads[0]}; after: {loads[1]} (other engineers' jobs on the same 2 cores). "
        f"Python {platform.python_version()}, NumPy {np.__version__}, SciPy {scipy.__version__}. "
        f"Whole study: {seconds_total:.0f} s wall, {cpu_total:.0f} CPU s.",
        "",
        "```",
        machine_summary(),
        "```",
        "",
    ]
    if skipped:
        lines += ["Not measured in this run: " + "; ".join(skipped) + ".", ""]
    lines += tables_markdown(rows)
    lines.append(END)
    record_section("accuracy_cost", "\n".join(lines))


def replace_group_tables(text: str, rows: list[Row], note: str) -> str:
    """``text`` (the study's RESULTS.md section) with the tables of the knob groups in
    ``rows`` replaced by theirs, each followed by ``note`` (``--record --only``).

    A group's block is its ``**group** —`` line to the blank line that ends its table; a
    group the section does not have yet is added before the section's end marker.
    """
    lines = text.split("\n")
    for group in dict.fromkeys(r.knob for r in rows):
        new = tables_markdown([r for r in rows if r.knob == group])
        new = new[:-1] + ["", note, ""]
        start = next((i for i, ln in enumerate(lines) if ln.startswith(f"**{group}** —")), None)
        if start is None:
            start = stop = lines.index(END)
        else:
            stop = start + 2  # the table's header line
            while stop < len(lines) and lines[stop].startswith("|"):
                stop += 1
            # a note of an earlier --only run stays replaced, not stacked
            if stop + 1 < len(lines) and lines[stop + 1].startswith("*Re-measured alone"):
                stop += 2
            stop += 1  # the blank line after the table
        lines[start:stop] = new
    return "\n".join(lines)


def record_only(rows: list[Row], names: list[str], now: str) -> None:
    """Re-record the tables of the knobs ``names`` alone in RESULTS.md's study section; the
    rest of the section (header, other knobs, plot) stays the whole study's."""
    text = RESULTS.read_text(encoding="utf-8")
    if BEGIN not in text or END not in text:
        raise SystemExit("--record --only needs a recorded whole study in RESULTS.md")
    section = text[text.index(BEGIN):text.index(END) + len(END)]
    loads = " ".join(f"{x:.2f}" for x in os.getloadavg())
    note = (f"*Re-measured alone on {now} (`accuracy_cost.py --record --only "
            f"{' '.join(names)}`, load average {loads} after it); the header above, the other "
            "tables and `accuracy_cost.png` are the whole study's.*")
    record_section("accuracy_cost", replace_group_tables(section, rows, note))


def readme_block(rows: list[Row], now: str) -> str | None:
    """The README's table of what each preset buys, from this run's whole frames."""
    from marineopt.render.plan import QUALITY_SETTINGS

    marks = preset_marks()
    groups = [g for g in dict.fromkeys(r.knob for r in rows) if g.startswith("whole frame")]
    if not groups:
        return None
    begin, end = section_markers(README_SECTION)
    head = ["| quality | settings |"] + [f" {g.removeprefix('whole frame: ')}: p99 dE00, CPU s |"
                                         for g in groups]
    lines = [begin,
             f"What each preset buys (`benchmarks/accuracy_cost.py --record`, {now}; written "
             "by that run, tables in `benchmarks/RESULTS.md`): p99 CIEDE2000 per pixel against "
             f"{_frame_label(**FRAME_REFERENCE)}, and the whole frame's CPU seconds (median of "
             f"{FRAME_REPEATS} runs on 2 cores; both tile workers' time counted).",
             "", "".join(head), "|:---|:---|" + "---:|" * len(groups)]
    for q in QUALITY_SETTINGS:
        cells, settings = [], ""
        for g in groups:
            r = next((r for r in rows if r.knob == g and q in _mark(marks, r).split("/")), None)
            if r is None:
                cells.append(" - |")
                continue
            settings = settings or r.setting
            cells.append(f" {_fmt(r.error)}, {r.seconds:.2g} s |")
        lines.append(f"| `{q}` | {settings} |" + "".join(cells))
    lines.append(end)
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record", action="store_true",
                    help="write benchmarks/RESULTS.md's section, benchmarks/accuracy_cost.png "
                         "and the README's preset table (tracked files)")
    ap.add_argument("--plot", type=Path, metavar="PATH",
                    help="also draw the plot into PATH (an untracked file of your choice)")
    ap.add_argument("--only", nargs="+", choices=list(KNOBS),
                    help="measure only these knobs (prints them; with --record, replaces "
                         "only their tables in RESULTS.md)")
    args = ap.parse_args(argv)
    if args.only and args.record and "quality" in args.only:
        ap.error("--record --only quality: the whole frames choose the presets and write the "
                 "README's table; record the whole study")
    load0 = " ".join(f"{x:.2f}" for x in os.getloadavg())
    t0, cpu0 = time.perf_counter(), cpu_seconds()
    rows: list[Row] = []
    skipped: list[str] = []
    for name, (func, title) in KNOBS.items():
        if args.only and name not in args.only:
            continue
        print(f"== {title}", flush=True)
        t1, c1, l1 = time.perf_counter(), cpu_seconds(), os.getloadavg()[0]
        try:
            new = func()
        except ImportError as exc:  # a module that has not landed yet
            skipped.append(f"{name} ({exc})")
            print(f"   skipped: {exc}")
            continue
        wall, cpu, l2 = time.perf_counter() - t1, cpu_seconds() - c1, os.getloadavg()[0]
        for g in dict.fromkeys(r.knob for r in new):
            _KNOB_LOAD[g] = (name, l1, l2, cpu, wall)
        rows += new
        for r in new:
            print(f"   {r.knob:24s} {r.setting:34s} error {_fmt(r.error):>9s}  "
                  f"{r.seconds:9.4f} s (IQR {r.time.spread:.2g})  {r.note}")
        print(f"   ({wall:.1f} s wall, {cpu:.1f} CPU s, load {l1:.2f} -> {l2:.2f})", flush=True)
    total, cpu_total = time.perf_counter() - t0, cpu_seconds() - cpu0
    load1 = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print()
    print("\n".join(preset_summary(rows)))
    if args.plot:
        plot(rows, args.plot)
        print(f"wrote {args.plot}")
    if args.record and args.only:
        record_only(rows, args.only, _now())
    elif args.record:
        now = _now()
        plot(rows, PLOT)
        print(f"wrote {PLOT}")
        record(rows, (load0, load1), skipped, total, cpu_total, now)
        block = readme_block(rows, now)
        if block is not None:
            record_section(README_SECTION, block, README, append=False)
    elif not args.plot:
        print("(tracked files not written: --record writes RESULTS.md, the plot and the "
              "README's table; --plot PATH draws the plot elsewhere)")
    print(f"total {total:.0f} s wall, {cpu_total:.0f} CPU s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
