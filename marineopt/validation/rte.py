"""The reference RTE solver against the canonical problems of Mobley et al. (1993), Table 5.

Each check solves one problem with :func:`marineopt.water.rte.solve_rte` (CDISORT with the
air-water surface outside it) and compares Ed, Eou and the nadir radiance Lu at the tabulated
optical depths with the average of the seven (problem 6: three) published models. Those
models are Monte Carlo codes, invariant imbedding (HydroLight) and a discrete-ordinate code,
none written here: this is a validation.

Tolerance per cell: the models' own spread ``s/x`` (issue 13), plus the printing precision of
the average (half a unit in its third digit, relative) and of s/x (0.0005). 40 of the 42 cells
lie within it. The other two are Ed deep in problem 2 (tau = 10 at albedo 0.9: +1.37 % against
s/x = 1.0 %; tau = 5 at albedo 0.2: +0.58 % against 0.2 %), where the seven 1993 models agree
most closely. They are a known deviation of those two checks, and not of the solver: the
solver's Ed does not move with the streams (identical to 6 digits at 32-192) nor much with the
interpolation of the Table 2 phase function between its nodes (+1.86 % linear in beta,
+1.20 % log-log, +1.37 % linear in beta sin psi, the reading used, at tau = 10), and an
independent Monte Carlo code run on the same problem definition, AOMC (Gimond, 1e8 photons,
``reference_data/water/gimond2025_aomc_mobley1993_problem2_ed.csv``), lies above the 1993
average at the same cells by about as much (+1.16 % and +0.30 %); the solver is +0.01, +0.10,
+0.20 % from AOMC at tau = 1, 5, 10 (albedo 0.9) and +0.00, +0.28, +1.67 % (albedo 0.2; at tau
= 10 AOMC prints 4 digits and tracks 1e8 photons through a 1e-4 attenuation)
(:func:`aomc_problem2_ed`, the figure and the paragraph). The deviation is then in the 1993 average
at those cells (a shared offset of the older models' Ed at depth, smaller than their spread
elsewhere), which the paper's data cannot resolve further.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from marineopt.validation._registry import register

#: Sun zenith angle of every canonical problem but 5 [deg] (Mobley et al. 1993, p. 7490).
SUN_ZENITH_DEG = 60.0
#: Streams for the sun's beam in the checks: Lu converged to about 0.3 % (96 vs 128 streams,
#: measured on problem 2; the pseudo-beams of the surface use solve_rte's 32).
STREAMS = 96
QUANTITIES = (("Ed", "Ed_W_m2_nm"), ("Eou", "Eou_W_m2_nm"), ("Lu", "Lu_W_m2_sr_nm"))
#: Table 5 prints every average with 3 significant digits and s/x with 3 decimals (CSV header).
_SIGNIFICANT_DIGITS = 3
_SX_PRECISION = 0.0005


def print_precision(x) -> np.ndarray:
    """Relative precision of a value printed with 3 significant digits (half a unit in the 3rd).

    ``half_last_digit`` cannot be used: 1.00e-4 parses to 1e-4 and would look like 1 digit.
    """
    x = np.asarray(x, dtype=float)
    return 0.5 * 10.0 ** (np.floor(np.log10(np.abs(x))) - (_SIGNIFICANT_DIGITS - 1)) / np.abs(x)


class ProblemResult(NamedTuple):
    """Solver against Table 5 for one problem (arrays over depth x quantity Ed, Eou, Lu)."""

    problem: int
    albedo: float
    optical_depth: np.ndarray
    ours: np.ndarray
    published: np.ndarray
    s_over_mean: np.ndarray
    #: |ours / published - 1| [relative]
    errors: np.ndarray
    #: s/x + printing precision [relative]
    tolerances: np.ndarray
    #: a dense profile for the figure: (tau, Ed, Eou, Lu)
    profile: tuple


def _phase(problem: int, nmom: int):
    from marineopt.water import rte

    if problem == 1:
        return rte.prepare_phase(rte.phase_rayleigh, nmom)
    ang, _ = rte._petzold_table()
    return rte.prepare_phase(rte.phase_petzold_mobley1993, nmom, breakpoints_deg=ang)


def mobley1993_problem(problem: int, albedo: float, *, streams: int = STREAMS) -> ProblemResult:
    """Solve canonical problem 1, 2 or 6 of Mobley et al. (1993) and compare with Table 5."""
    from marineopt import _reference
    from marineopt.water import rte

    t = _reference.load("water/mobley1993_table5_canonical_problems").data
    rows = t[(t.problem == problem) & np.isclose(t.albedo_single_scattering, albedo)]
    if rows.empty:
        raise ValueError(f"no Table 5 rows for problem {problem}, albedo {albedo}")
    tau = rows.optical_depth.to_numpy(float)
    bottom = dict(bottom_optical_depth=5.0, bottom_albedo=0.5) if problem == 6 else {}
    tau_max = 5.0 if problem == 6 else 10.0
    dense = np.linspace(0.0, tau_max, 11)
    allt = np.unique(np.concatenate([tau, dense]))
    res = rte.solve_rte(allt, albedo, _phase(problem, max(streams, 32)), SUN_ZENITH_DEG,
                        streams=streams,
                        n_water=rte.N_WATER_MOBLEY1993, **bottom)
    idx = np.searchsorted(allt, tau)
    ours = np.stack([res.ed[idx], res.eou[idx], res.lu_nadir[idx]], axis=1)
    pub = np.stack([rows[c].to_numpy(float) for _, c in QUANTITIES], axis=1)
    sx = np.stack([rows[f"{q}_s_over_mean"].to_numpy(float) for q, _ in QUANTITIES], axis=1)
    err = np.abs(ours / pub - 1.0)
    tol = sx + print_precision(pub) + _SX_PRECISION
    return ProblemResult(problem, albedo, tau, ours, pub, sx, err, tol,
                         (allt, res.ed, res.eou, res.lu_nadir))


def aomc_problem2_ed(albedo: float) -> tuple[np.ndarray, np.ndarray]:
    """(optical depths, Ed) of problem 2 by the independent AOMC Monte Carlo code (Gimond,
    ``reference_data/water/gimond2025_aomc_mobley1993_problem2_ed.csv``). [-, W m⁻² nm⁻¹]"""
    from marineopt import _reference

    t = _reference.load("water/gimond2025_aomc_mobley1993_problem2_ed").data
    rows = t[np.isclose(t.albedo_single_scattering, albedo)]
    return rows.optical_depth.to_numpy(float), rows.Ed_W_m2_nm.to_numpy(float)


#: The cells beyond s/x (module docstring): (problem, albedo) -> the optical depth of Ed.
KNOWN_DEVIATION_CELLS = {(2, 0.9): 10.0, (2, 0.2): 5.0}


def _check(ctx, problem: int, albedo: float):
    r = mobley1993_problem(problem, albedo)
    ratio = r.errors / r.tolerances
    fig, (ax, ax2) = ctx.figure(ncols=2, width=11.0, height=4.6)
    tau_d, ed, eou, lu = r.profile
    for k, (q, arr, c) in enumerate((("Ed", ed, "C0"), ("Eou", eou, "C2"), ("Lu", lu, "C3"))):
        ax.semilogx(arr, tau_d, color=c, label=f"{q}: CDISORT + surface scheme")
        ax.errorbar(r.published[:, k], r.optical_depth,
                    xerr=r.s_over_mean[:, k] * r.published[:, k], fmt="o", color=c,
                    mfc="none", capsize=3, label=f"{q}: Mobley et al. 1993 Table 5 (±s)")
        off = (k - 1) * 0.12
        ax2.errorbar(100.0 * (r.ours[:, k] / r.published[:, k] - 1.0), r.optical_depth + off,
                     xerr=100.0 * r.tolerances[:, k], fmt="o", color=c, capsize=3, label=q)
    aomc = ""
    if problem == 2:
        tau_a, ed_a = aomc_problem2_ed(albedo)
        ax.semilogx(ed_a, tau_a, "x", color="C0", ms=8, label="Ed: AOMC Monte Carlo (Gimond)")
        ed_ours = np.interp(tau_a, tau_d, ed)
        ax2.plot(100.0 * (ed_a / np.interp(tau_a, r.optical_depth, r.published[:, 0]) - 1.0),
                 tau_a - 0.12, "x", color="C0", ms=8, label="Ed: AOMC / model average - 1")
        aomc = (" An independent Monte Carlo code, AOMC (Gimond; github:mgimond/aomc, "
                "comparison/mobley2, 1e8 photons), on the same problem: Ed "
                + ", ".join(f"tau {t:g}: {100 * (a / p - 1):+.2f} % from the 1993 average, "
                            f"ours {100 * (o / a - 1):+.2f} % from AOMC"
                            for t, a, p, o in zip(tau_a, ed_a, r.published[:, 0], ed_ours))
                + ".")
    ax.invert_yaxis()
    ax.set_ylabel("optical depth tau")
    ax.set_xlabel("Ed, Eou [W m-2 nm-1];  Lu [W m-2 sr-1 nm-1]  (E_perp = 1)")
    ax.set_title(f"Mobley et al. 1993 problem {problem}, albedo {albedo:g}")
    ax.legend(fontsize=7, loc="lower right")
    ax2.axvline(0.0, color="k", lw=0.8)
    ax2.invert_yaxis()
    ax2.set_xlabel("ours / model average - 1 [%]  (bars: tolerance, s/x + print precision)")
    ax2.set_ylabel("optical depth tau")
    ax2.set_title("Difference from the seven-model average" if problem != 6
                  else "Difference from the three-model average")
    ax2.legend(fontsize=8)
    cells = "; ".join(
        f"tau {t:g}: " + ", ".join(f"{q} {100 * (o / p - 1):+.1f} % (tolerance {100 * tl:.1f} %)"
                                   for (q, _), o, p, tl in zip(QUANTITIES, ro, rp, rt))
        for t, ro, rp, rt in zip(r.optical_depth, r.ours, r.published, r.tolerances))
    within = int(np.sum(r.errors <= r.tolerances))
    paragraph = (
        "Reference: Mobley et al. (1993), Appl. Opt. 32, 7484, Table 5: the average of "
        f"{'three' if problem == 6 else 'seven'} independent radiative-transfer models (Monte "
        "Carlo, invariant imbedding, discrete ordinates) for canonical problem "
        f"{problem} (flat surface, n = 1.34, black sky, sun at 60 deg, E_perp = 1; "
        f"{'Rayleigh' if problem == 1 else 'Petzold particle (Table 2)'} phase function, "
        f"single-scattering albedo {albedo:g}"
        f"{', Lambertian bottom of reflectance 0.5 at tau = 5' if problem == 6 else ', deep'}). "
        f"Ours: CDISORT with {STREAMS} streams (32 for the surface's pseudo-beams), the sun refracted and the internal reflection "
        "at the surface fed back (marineopt.water.rte). Metric: the worst cell's |ours/mean - 1| "
        "divided by its tolerance, the models' spread s/x plus the printing precision (<= 1 "
        f"passes). Measured: {cells}. {within} of {r.errors.size} cells lie within it.{aomc}"
    )
    return ctx.result(metric="max over cells of |ours/mean - 1| / (s/x + print precision)",
                      value=float(np.max(ratio)), tolerance=1.0, paragraph=paragraph,
                      figure=fig, unit="fraction of tolerance")


def _known_deviation(problem: int, albedo: float) -> str:
    tau = KNOWN_DEVIATION_CELLS.get((problem, albedo))
    if tau is None:
        return ""
    return (f"Ed at tau = {tau:g} lies beyond the 1993 models' spread s/x "
            f"({'+1.37 % against s/x = 1.0 %' if albedo == 0.9 else '+0.58 % against 0.2 %'}); "
            "every other cell is within it. Not the solver's: Ed is stream-converged (32-192 "
            "streams agree to 6 digits), the phase function's interpolation moves it less, and "
            "the independent AOMC Monte Carlo lies above the 1993 average there by about as much "
            f"({'+1.16 %' if albedo == 0.9 else '+0.30 %'}; the solver is "
            f"{'+0.20 %' if albedo == 0.9 else '+0.28 %'} from AOMC there): the offset is the "
            "1993 average's at that cell (numbers in the paragraph).")


def _register(problem: int, albedo: float) -> None:
    tag = f"{albedo:g}".replace(".", "")
    register(
        f"rte_mobley1993_p{problem}_w{tag}",
        reference=f"Mobley et al. 1993 Table 5, problem {problem}, albedo {albedo:g}",
        title=f"RTE solver vs Mobley et al. 1993: problem {problem}, albedo {albedo:g}",
        requires=("nanodisort", "marineopt.water.rte"),
        kind="validation", known_deviation=_known_deviation(problem, albedo),
    )(lambda ctx: _check(ctx, problem, albedo))


for _p, _w in ((1, 0.9), (1, 0.2), (2, 0.9), (2, 0.2), (6, 0.2)):
    _register(_p, _w)
