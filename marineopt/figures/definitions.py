"""The paper's figures as data: named scenes, each a built-in preset plus field overrides.

A figure is one TOML file beside this module (``marineopt/figures/<name>.toml``)::

    title = "..."                 # the sheet's title
    paper = "..."                 # what the paper's figure shows, and where
    exposure = "per-panel"        # or "shared": one exposure for every panel
    caption = ["water.type", "water.depth_m", "derived.whitecap_coverage"]
    preset = "tropical"           # the panels' preset (a panel may name its own)
    set.camera.pitch_deg = -30.0  # overrides shared by every panel (TOML dotted keys)

    [[panel]]
    name = "depth-1m"
    label = "1 m"
    set.water.depth_m = 1.0       # this panel's overrides, on top of the figure's

A panel's scene is the preset's own TOML table with the figure's ``set`` and then the
panel's ``set`` merged into it, read by :func:`marineopt.render.scene.parse_scene`, so every
field is range-checked as in a scene file, and the usual alternatives apply (a ``time``
replaces the preset's sun angles only if the preset gave none: give the alternative's keys
that the preset lacks). Captions are made from the resolved scene (:func:`caption_items`),
never typed in the definition: ``caption`` lists scene field paths (``section.field``) and
derived quantities (``derived.<name>``, :data:`DERIVED`).
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from typing import Any, Callable

from marineopt.render.scene import PRESETS, Scene, SceneError, parse_scene

__all__ = [
    "DERIVED",
    "EXPOSURES",
    "FIGURES",
    "PANEL_SIZE_PX",
    "Figure",
    "Panel",
    "caption_items",
    "figure_definition",
    "format_parameter",
    "load_figure",
    "panel_size",
    "parameter_value",
]

#: The figures, in the paper's order: name -> the paper's figure it reproduces.
FIGURES: dict[str, str] = {
    "plate": "colour plate: deep ocean, muddy coastal and tropical water",
    "fig3": "Fig. 3: the colour of clear water over a bright bottom with depth",
    "fig4": "Fig. 4: one scene under clear, hazy and stormy skies",
    "fig6": "Fig. 6: Crater Lake, a fresh-water caldera lake",
}

#: Panel size when the caller gives none [pixels]: four panels across stay under 2000 px.
PANEL_SIZE_PX = (480, 270)

#: How panels are exposed: each by its own log-average key (a camera's auto exposure), or
#: all by the log-average key of every panel together (brightness compared across panels).
EXPOSURES = ("per-panel", "shared")

_FIGURE_KEYS = {"title", "paper", "exposure", "caption", "preset", "set", "panel", "columns"}
_PANEL_KEYS = {"name", "label", "preset", "set"}


def _hs_m(scene: Scene) -> float:
    from marineopt.render.surface import scene_sea
    from marineopt.waves.sea import is_calm_wind

    return 0.0 if is_calm_wind(scene.wind.speed_m_s) else float(scene_sea(scene).hs_m)


def _whitecap_coverage(scene: Scene) -> float:
    from marineopt.render.surface import foam_coverage

    return foam_coverage(scene)


def _sun_elevation_deg(scene: Scene) -> float:
    return scene.sky.sun_angles_deg()[0] if scene.sky.has_sun else math.nan


def _sun_azimuth_deg(scene: Scene) -> float:
    return scene.sky.sun_angles_deg()[1] if scene.sky.has_sun else math.nan


#: Derived quantities a caption may show (``derived.<name>``): (label, unit, function of
#: the scene). Each is the library's own computation, the one the renderer uses.
DERIVED: dict[str, tuple[str, str, Callable[[Scene], float]]] = {
    # Monahan's whitecap fraction, paper eq. (2) (marineopt.foam), as the renderer places it
    "whitecap_coverage": ("whitecaps", "%", _whitecap_coverage),
    # 4 sqrt(m0) of the scene's sea (JONSWAP or TMA in shallow water; marineopt.waves.sea)
    "hs_m": ("Hs", "m", _hs_m),
    # from the angles, or from time and place by pvlib's SPA (marineopt.sky.sun)
    "sun_elevation_deg": ("sun elevation", "deg", _sun_elevation_deg),
    "sun_azimuth_deg": ("sun azimuth", "deg", _sun_azimuth_deg),
}

#: Caption labels of scene fields (others: the field name without its unit suffix).
_LABELS = {
    "water.type": "Jerlov",
    "water.depth_m": "depth",
    "water.bottom_albedo": "bottom albedo",
    "water.turbidity": "water turbidity",
    "water.salinity_psu": "salinity",
    "wind.speed_m_s": "wind",
    "wind.fetch_m": "fetch",
    "sky.atmospheric_turbidity": "sky turbidity T",
    "sky.model": "sky model",
    "sky.sun_elevation_deg": "sun elevation",
    "sky.sun_azimuth_deg": "sun azimuth",
    "temperatures.air_c": "air",
    "temperatures.water_c": "water",
    "camera.height_m": "camera height",
    "camera.pitch_deg": "camera pitch",
    "camera.yaw_deg": "camera yaw",
    "surface.choppiness": "choppiness",
}

#: Unit suffixes of scene field names and how a caption writes them.
_UNITS = (("_m_s", "m/s"), ("_deg", "deg"), ("_psu", "PSU"), ("_c", "°C"), ("_m", "m"),
          ("_s", "s"))


@dataclass(frozen=True)
class Panel:
    """One panel of a figure: its resolved scene and what made it.

    Attributes
    ----------
    name, label : str
        Identifier (``depth-1m``) and the caption's heading (``1 m``).
    preset : str
        The built-in preset the scene starts from.
    overrides : dict
        The fields set on top of the preset, ``{"section.field": value}`` (the figure's
        shared ones, then the panel's own, then the caller's size and quality).
    panel_overrides : tuple of str
        The field paths this panel sets itself (its caption always shows them).
    scene : Scene
    """

    name: str
    label: str
    preset: str
    overrides: dict[str, Any]
    panel_overrides: tuple[str, ...]
    scene: Scene


@dataclass(frozen=True)
class Figure:
    """A figure: its panels, caption fields and exposure rule (see the module docstring)."""

    name: str
    title: str
    paper: str
    exposure: str
    caption: tuple[str, ...]
    columns: int
    panels: tuple[Panel, ...] = field(default_factory=tuple)


def figure_definition(name: str) -> dict[str, Any]:
    """The figure's TOML definition as parsed (``marineopt/figures/<name>.toml``)."""
    if name not in FIGURES:
        raise ValueError(f"figure {name!r} is not one of {', '.join(FIGURES)}")
    text = resources.files("marineopt.figures").joinpath(f"{name}.toml").read_text("utf-8")
    return tomllib.loads(text)


def _preset_table(name: str) -> dict[str, Any]:
    if name not in PRESETS:
        raise SceneError(f"preset {name!r} is not one of {', '.join(PRESETS)}")
    text = resources.files("marineopt").joinpath("presets", f"{name}.toml").read_text("utf-8")
    return tomllib.loads(text)


def _flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"water": {"depth_m": 1}}`` -> ``{"water.depth_m": 1}`` (sub-tables of a section,
    such as ``render.effects``, stay dotted too)."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, path + "."))
        else:
            out[path] = value
    return out


def _set_path(table: dict[str, Any], path: str, value: Any) -> None:
    keys = path.split(".")
    for key in keys[:-1]:
        sub = table.setdefault(key, {})
        if not isinstance(sub, dict):
            raise SceneError(f"{path}: {key} is a value, not a table")
        table = sub
    table[keys[-1]] = value


def panel_size(width: int | None = None, height: int | None = None) -> tuple[int, int]:
    """Panel size [pixels]: :data:`PANEL_SIZE_PX`, or the given sides; one side alone keeps
    the default's aspect ratio (16:9)."""
    w0, h0 = PANEL_SIZE_PX
    if width is None and height is None:
        return w0, h0
    if height is None:
        return int(width), max(1, round(width * h0 / w0))
    if width is None:
        return max(1, round(height * w0 / h0)), int(height)
    return int(width), int(height)


def _check_keys(where: str, table: dict[str, Any], allowed: set[str]) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ValueError(f"{where}: {unknown[0]} is not a known key; known keys: "
                         f"{', '.join(sorted(allowed))}")


def load_figure(name: str, *, width: int | None = None, height: int | None = None,
                quality: str | None = None) -> Figure:
    """Resolve figure ``name`` (:data:`FIGURES`) into panels with valid scenes.

    Parameters
    ----------
    name : str
    width, height : int, optional
        Panel size [pixels] (:func:`panel_size`; default :data:`PANEL_SIZE_PX`).
    quality : str, optional
        Render quality of every panel (default: each scene's own).

    Raises
    ------
    SceneError
        A panel's scene is invalid; the message names the figure, the panel and the field.
    """
    spec = figure_definition(name)
    _check_keys(f"figure {name}", spec, _FIGURE_KEYS)
    exposure = spec.get("exposure", "per-panel")
    if exposure not in EXPOSURES:
        raise ValueError(f"figure {name}: exposure {exposure!r} is not one of "
                         f"{', '.join(EXPOSURES)}")
    caption = tuple(spec.get("caption", ()))
    for path in caption:
        if path.startswith("derived."):
            if path.split(".", 1)[1] not in DERIVED:
                raise ValueError(f"figure {name}: caption {path} is not one of "
                                 + ", ".join(f"derived.{k}" for k in DERIVED))
    w, h = panel_size(width, height)
    size = {"render.width": w, "render.height": h}
    if quality is not None:
        size["render.quality"] = quality
    shared = _flatten(spec.get("set", {}))
    panels = []
    for k, p in enumerate(spec.get("panel", [])):
        pname = p.get("name", f"panel{k + 1}")
        _check_keys(f"figure {name}, panel {pname}", p, _PANEL_KEYS)
        preset_name = p.get("preset", spec.get("preset"))
        if preset_name is None:
            raise ValueError(f"figure {name}, panel {pname}: no preset (give preset in the "
                             "panel or the figure)")
        own = _flatten(p.get("set", {}))
        overrides = {**shared, **own, **size}
        table = copy.deepcopy(_preset_table(preset_name))
        for path, value in overrides.items():
            _set_path(table, path, value)
        try:
            scene = parse_scene(table, name=f"{name}-{pname}")
        except SceneError as exc:
            raise SceneError(f"figure {name}, panel {pname}: {exc}") from None
        panels.append(Panel(pname, p.get("label", pname), preset_name,
                            {**shared, **own}, tuple(own), scene))
    if not panels:
        raise ValueError(f"figure {name} has no [[panel]]")
    columns = int(spec.get("columns", len(panels)))
    return Figure(name, spec.get("title", name), spec.get("paper", FIGURES[name]), exposure,
                  caption, max(1, min(columns, len(panels))), tuple(panels))


# --------------------------------------------------------------------------- captions
def parameter_value(scene: Scene, path: str) -> Any:
    """The value of ``section.field`` (or ``derived.<name>``, :data:`DERIVED`) in ``scene``."""
    section, _, key = path.partition(".")
    if section == "derived":
        return DERIVED[key][2](scene)
    obj: Any = scene
    for part in path.split("."):
        obj = obj[part] if isinstance(obj, dict) else getattr(obj, part)
    return obj


def _number(value: float, digits: int = 6) -> str:
    """A scene value as the file has it (6 significant digits); derived ones to 3."""
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:.{digits}g}"


def format_parameter(path: str, value: Any) -> str:
    """One caption item: ``depth 4 m``, ``Jerlov IB``, ``whitecaps 3.6 %``, ``deep water``."""
    section, _, key = path.partition(".")
    if section == "derived":
        label, unit, _ = DERIVED[key]
        if unit == "%":
            return f"{label} {_number(100.0 * value, 3)} %"
        return f"{label} {_number(value, 3)} {unit}"
    if path == "water.depth_m" and math.isinf(value):
        return "deep water (no bottom)"
    label, unit = _LABELS.get(path), ""
    for suffix, text in _UNITS:
        if key.endswith(suffix):
            unit = text
            label = label or key[: -len(suffix)].replace("_", " ")
            break
    label = label or key.replace("_", " ")
    if isinstance(value, bool):
        text = "on" if value else "off"
    elif isinstance(value, (int, float)):
        text = _number(float(value)) if isinstance(value, float) else str(value)
    elif isinstance(value, (list, tuple)):
        text = "(" + ", ".join(_number(float(v)) for v in value) + ")"
    else:
        text = str(value)
    return f"{label} {text} {unit}".rstrip()


def caption_items(figure: Figure) -> tuple[list[list[str]], list[str]]:
    """The captions of ``figure``: (one list of items per panel, the items common to all).

    Every item is formatted from the panel's resolved scene (:func:`parameter_value`), so a
    caption cannot disagree with what was rendered. A caption field whose text is the same
    in every panel goes into the common list (of a one-panel figure: into the panel's
    caption); the fields a panel sets itself are always in its own caption.
    """
    fields_ = list(figure.caption)
    for p in figure.panels:
        fields_ += [f for f in p.panel_overrides if f not in fields_ and
                    not f.startswith("render.")]
    text = {f: [format_parameter(f, parameter_value(p.scene, f)) for p in figure.panels]
            for f in fields_}
    one = len(figure.panels) == 1
    set_by_a_panel = {f for p in figure.panels for f in p.panel_overrides}
    common_fields = [] if one else [f for f in figure.caption if len(set(text[f])) == 1
                                    and f not in set_by_a_panel]
    per_panel = []
    for k, p in enumerate(figure.panels):
        per_panel.append([text[f][k] for f in fields_ if f not in common_fields and
                          (f in figure.caption or f in p.panel_overrides)])
    return per_panel, [text[f][0] for f in common_fields]
