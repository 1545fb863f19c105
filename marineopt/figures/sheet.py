"""Render a figure's panels and compose them into a captioned contact sheet (matplotlib).

:func:`write_figures` is what ``marineopt figures`` calls: it resolves the figures
(:func:`~marineopt.figures.definitions.load_figure`), refuses to replace an existing sheet
unless ``overwrite=True`` before any panel is rendered (as ``render --overwrite`` and
``validate --overwrite`` do), renders every panel with :func:`marineopt.render.render_scene`,
exposes and tone-maps them (:func:`~marineopt.render.renderer.display_srgb`), and writes each
sheet ``DIR/<figure>.png`` atomically. The PNG carries no time stamp or version, so the same
code and arguments give the same bytes.
"""

from __future__ import annotations

import os
import textwrap
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from marineopt._io import OutputExistsError, atomic_path
from marineopt.figures.definitions import (FIGURES, Figure, Panel, caption_items, load_figure,
                                           parameter_value)

__all__ = ["FigureResult", "PanelResult", "compose_sheet", "render_figure", "sheet_path",
           "write_figures"]

#: Sheet layout [pixels at :data:`_DPI`]: margin, title band, caption line height, and the
#: narrowest column (so captions stay legible beside thumbnail-sized panels).
_DPI = 100
_MARGIN_PX = 12
_TITLE_PX = 30
_LINE_PX = 14
_MIN_COLUMN_PX = 220
#: Caption text size [pt] and its mean character width at that size [pixels] (DejaVu Sans,
#: matplotlib's default font: about 0.55 em), used only to wrap the caption lines.
_FONT_PT = 8.5
_CHAR_PX = 0.55 * _FONT_PT * _DPI / 72.0


@dataclass
class PanelResult:
    """A rendered panel: encoded sRGB in [0, 1], the render's plan and timings."""

    panel: Panel
    srgb: np.ndarray
    key_cd_m2: float
    seconds: float
    plan: Any


@dataclass
class FigureResult:
    """A written sheet: its path, the figure, the panels and their captions."""

    figure: Figure
    path: Path
    panels: list[PanelResult]
    captions: list[list[str]]
    common: list[str]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: the sheet's path and, per panel, its parameters and settings."""
        panels = []
        for r, cap in zip(self.panels, self.captions):
            s = r.panel.scene
            params = {f: parameter_value(s, f) for f in self.figure.caption}
            params.update({f: parameter_value(s, f) for f in r.panel.overrides
                           if not f.startswith("render.")})
            panels.append({"name": r.panel.name, "label": r.panel.label,
                           "preset": r.panel.preset, "overrides": r.panel.overrides,
                           "parameters": params, "caption": cap,
                           "width_px": s.render.width, "height_px": s.render.height,
                           "quality": s.render.quality,
                           "exposure_key_cd_m2": r.key_cd_m2,
                           "seconds_render": r.seconds,
                           "effects_enabled": [k for k, d in r.plan.effects.items()
                                               if d.enabled]})
        return {"name": self.figure.name, "title": self.figure.title,
                "paper": self.figure.paper, "output": str(self.path),
                "exposure": self.figure.exposure, "caption_common": self.common,
                "panels": panels}


def sheet_path(out_dir: str | os.PathLike, name: str) -> Path:
    """Where figure ``name``'s sheet goes: ``out_dir/<name>.png``."""
    return Path(out_dir) / f"{name}.png"


def render_figure(figure: Figure, *,
                  progress: Callable[[Panel], None] | None = None) -> list[PanelResult]:
    """Render every panel of ``figure`` and expose it by the figure's rule.

    ``"per-panel"``: each panel by its own log-average key (Reinhard et al. 2002, as
    ``render`` does); ``"shared"``: one key from the log-average luminance of all panels
    together (:func:`marineopt.spectral.auto_key`). ``progress`` is called after each panel.
    """
    from marineopt.render.renderer import display_srgb, render_scene
    from marineopt.spectral import auto_key

    rendered = []
    for panel in figure.panels:
        t0 = time.perf_counter()
        result = render_scene(panel.scene)
        rendered.append((panel, result, time.perf_counter() - t0))
        if progress is not None:
            progress(panel)
    shared = None
    if figure.exposure == "shared":
        shared = auto_key(np.concatenate([r.xyz[..., 1].ravel() for _, r, _ in rendered]))
    out = []
    for panel, result, seconds in rendered:
        key = shared if shared is not None else auto_key(result.xyz[..., 1])
        srgb = display_srgb(result.xyz, key=key)
        out.append(PanelResult(panel, srgb, float(key), seconds, result.plan))
    return out


def _wrap(items: Sequence[str], width_px: float) -> list[str]:
    """Caption items joined by commas into lines of at most ``width_px``, breaking between
    items (an item longer than a line is wrapped inside)."""
    chars = max(12, int(width_px / _CHAR_PX))
    lines: list[str] = []
    for k, item in enumerate(items):
        item += "," if k < len(items) - 1 else ""
        if lines and len(lines[-1]) + 1 + len(item) <= chars:
            lines[-1] += " " + item
        else:
            lines += textwrap.wrap(item, width=chars) or [item]
    return lines


def compose_sheet(figure: Figure, panels: Sequence[PanelResult], path: str | os.PathLike, *,
                  captions: Sequence[Sequence[str]], common: Sequence[str],
                  overwrite: bool = False) -> Path:
    """Lay the panels out in ``figure.columns`` columns, each with its label and caption
    lines, the title above and the common parameters below; write the PNG atomically.

    Panels are shown at their rendered size (one image pixel per sheet pixel).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as MplFigure

    cols = figure.columns
    rows = -(-len(panels) // cols)
    pw = max(p.srgb.shape[1] for p in panels)
    ph = max(p.srgb.shape[0] for p in panels)
    col_w = max(pw, _MIN_COLUMN_PX)
    wrapped = [[p.panel.label] + _wrap(c, col_w) for p, c in zip(panels, captions)]
    cap_lines = max(len(w) for w in wrapped)
    cell_h = ph + 4 + cap_lines * _LINE_PX + _MARGIN_PX
    width = cols * col_w + (cols + 1) * _MARGIN_PX
    foot = _wrap(common, width - 2 * _MARGIN_PX)
    foot = (["all panels: " + foot[0]] + foot[1:]) if foot else []
    paper = _wrap([figure.paper], width - 2 * _MARGIN_PX)
    height = (_MARGIN_PX + _TITLE_PX + rows * cell_h + (len(foot) + len(paper)) * _LINE_PX
              + _MARGIN_PX)
    fig = MplFigure(figsize=(width / _DPI, height / _DPI), dpi=_DPI, facecolor="white")
    FigureCanvasAgg(fig)

    def fx(x_px):
        return x_px / width

    def fy(y_px):  # from the top
        return 1.0 - y_px / height

    fig.text(fx(_MARGIN_PX), fy(_MARGIN_PX), figure.title, fontsize=12, weight="bold",
             va="top", ha="left")
    for k, (p, lines) in enumerate(zip(panels, wrapped)):
        r, c = divmod(k, cols)
        x0 = _MARGIN_PX + c * (col_w + _MARGIN_PX)
        y0 = _MARGIN_PX + _TITLE_PX + r * cell_h
        h, w = p.srgb.shape[:2]
        xi = x0 + (col_w - w) / 2.0
        ax = fig.add_axes((fx(xi), fy(y0 + h), w / width, h / height))
        ax.imshow(np.clip(p.srgb, 0.0, 1.0), interpolation="nearest", aspect="auto")
        ax.set_axis_off()
        for j, line in enumerate(lines):
            fig.text(fx(x0), fy(y0 + h + 4 + j * _LINE_PX), line, fontsize=_FONT_PT,
                     weight="bold" if j == 0 else "normal", va="top", ha="left")
    y = _MARGIN_PX + _TITLE_PX + rows * cell_h
    for j, line in enumerate(foot + paper):
        fig.text(fx(_MARGIN_PX), fy(y + j * _LINE_PX), line, fontsize=_FONT_PT, va="top",
                 ha="left", style="italic" if j >= len(foot) else "normal")
    with atomic_path(path, overwrite=overwrite) as tmp:
        fig.savefig(tmp, format="png", dpi=_DPI, metadata={"Software": None})
    return Path(path)


def write_figures(out_dir: str | os.PathLike, *, only: Iterable[str] | None = None,
                  width: int | None = None, height: int | None = None,
                  quality: str | None = None, overwrite: bool = False,
                  progress: Callable[[Panel], None] | None = None) -> list[FigureResult]:
    """Render the figures (all of :data:`FIGURES`, or ``only`` these) into ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Directory for the sheets ``<figure>.png`` (created if needed).
    only : iterable of str, optional
        Figure names; unknown names raise ValueError.
    width, height : int, optional
        Panel size [pixels] (:func:`~marineopt.figures.definitions.panel_size`).
    quality : str, optional
        Render quality of every panel (default: each scene's own).
    overwrite : bool
        Replace existing sheets. Without it, :class:`~marineopt._io.OutputExistsError` is
        raised before any panel is rendered if one of the sheets exists.
    progress : callable, optional
        Called with each panel after it is rendered.
    """
    names = list(FIGURES) if only is None else list(dict.fromkeys(only))
    for n in names:
        if n not in FIGURES:
            raise ValueError(f"figure {n!r} is not one of {', '.join(FIGURES)}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OutputExistsError(f"{out} exists and is not a directory")
    targets = [sheet_path(out, n) for n in names]
    if not overwrite:
        for t in targets:
            if t.exists():
                raise OutputExistsError(f"{t} exists; pass overwrite=True (--overwrite) to "
                                        "replace it")
    figures = [load_figure(n, width=width, height=height, quality=quality) for n in names]
    out.mkdir(parents=True, exist_ok=True)
    results = []
    for figure, target in zip(figures, targets):
        panels = render_figure(figure, progress=progress)
        captions, common = caption_items(figure)
        compose_sheet(figure, panels, target, captions=captions, common=common,
                      overwrite=overwrite)
        results.append(FigureResult(figure, target, panels, captions, common))
    return results
