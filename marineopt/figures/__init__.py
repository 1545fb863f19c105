"""marineopt.figures: the paper's figure set from named scenes, as captioned contact sheets.

Each figure is data (a TOML file here: a built-in preset per panel plus field overrides,
see :mod:`marineopt.figures.definitions`); :mod:`marineopt.figures.sheet` renders the panels
and composes the sheets. ``marineopt figures --out DIR`` is the command-line front end.
"""

from __future__ import annotations

from marineopt.figures.definitions import (DERIVED, FIGURES, PANEL_SIZE_PX, Figure, Panel,
                                           caption_items, figure_definition, load_figure)
from marineopt.figures.sheet import compose_sheet, render_figure, write_figures

__all__ = ["DERIVED", "FIGURES", "PANEL_SIZE_PX", "Figure", "Panel", "caption_items",
           "compose_sheet", "figure_definition", "load_figure", "render_figure",
           "write_figures"]
