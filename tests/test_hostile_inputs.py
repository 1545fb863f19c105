"""Hostile inputs through every option of every command and every numeric scene field.

The table is built by introspection (issue 12): every option of every click command
registered in :data:`marineopt.cli.main.COMMANDS` and every numeric field of the
scene sections in :mod:`marineopt.render.scene`, so a new option or field cannot
escape it (``test_every_option_is_swept_or_exempt`` fails on an option whose type it
does not know). Each run must end

- with status 0 and a finite answer: no NaN or inf reaching the JSON encoder (which
  would silently write ``null``), in a CSV, an ``.npy`` image or a mesh's points, or
- with status 2 and one ``Error:`` line, alone on stderr (no usage block), that names the
  value (and, for a number, the allowed range or values),

never with a traceback. Everything runs in-process through click's CliRunner at tiny
sizes (16-cell surfaces, 8x6 images, 3 wavelengths): ~1700 runs in about 35 s of CPU.
"""

from __future__ import annotations

import math
import re
import tomllib
import typing

import click
import numpy as np
import pytest
from click.testing import CliRunner

from marineopt.cli import _common
from marineopt.cli._common import FloatList, Length
from marineopt.cli._scheduler import FrameSpec, SchedulerAddress
from marineopt.cli.main import COMMANDS, main
from marineopt.cli.surface import ResolutionOrAuto, SizeOrAuto
from marineopt.render import scene as scene_mod

# --------------------------------------------------------------------------- values
#: The issue's hostile values: nan, inf, -inf, -1, 0, 1e400 (overflows to inf), -0,
#: 1e-320 (subnormal), text, empty, a list, hex.
HOSTILE = ("nan", "inf", "-inf", "-1", "0", "1e400", "-0", "1e-320", "abc", "", "1,2", "0x10")
#: Finite but extreme, for options that take real numbers (overflow downstream).
EXTREME_FLOAT = ("1e300", "-1e300")
#: Larger than any machine integer.
HUGE_INT = ("1" + "0" * 30,)
#: Malformed lists and ranges for list options.
BAD_LISTS = ("0:1:0", "0:1e400:1", "nan:1:1", "0:1:1e-320", "5:1:1", "1,nan", "1,,2", "1:2")
#: Lengths with units.
BAD_LENGTHS = ("1e-320km", "-1km", "infkm", "1e300km", "km")

VALUES_BY_TYPE: dict[type, tuple[str, ...]] = {
    click.types.FloatParamType: HOSTILE + EXTREME_FLOAT,
    click.types.FloatRange: HOSTILE + EXTREME_FLOAT,
    click.types.IntParamType: HOSTILE + HUGE_INT,
    click.types.IntRange: HOSTILE + HUGE_INT,
    Length: HOSTILE + EXTREME_FLOAT + BAD_LENGTHS,
    SizeOrAuto: HOSTILE + EXTREME_FLOAT + BAD_LENGTHS,
    ResolutionOrAuto: HOSTILE + HUGE_INT,
    FloatList: HOSTILE + EXTREME_FLOAT + BAD_LISTS,
    FrameSpec: HOSTILE + EXTREME_FLOAT + BAD_LISTS + ("0:1:0.3", "-1:1:1", "0:2e6:1"),
    SchedulerAddress: HOSTILE + ("tcp://", "tcp://host", "tcp://host:0", "tcp://h:99999",
                                 "udp://127.0.0.1:1"),
    # names, times, check names: the same text values (they must not crash either)
    click.types.StringParamType: HOSTILE,
}
#: Not swept, with the reason: click itself checks a Choice against its list and a
#: flag takes no value; paths name the files a command writes.
EXEMPT_TYPES = (click.Choice, click.Path)

# --------------------------------------------------------------------------- commands
_SUN_TIME = ["--time", "2026-06-21T20:00:00Z", "--latitude", "42.94", "--longitude", "-122.1"]
_SMALL_SEA = ["--wind-speed", "8", "--fetch", "50km", "--size", "100", "--resolution", "16"]

#: A fast, valid invocation per command; the swept option is put into it (replacing
#: the option if present). Outputs go to the test's temporary directory.
BASE: dict[str, list[str]] = {
    "spectrum": ["--wind-speed", "10", "--fetch", "100km", "--csv", "s.csv", "--overwrite",
                 "--json"],
    "foam": ["--wind-speed", "5,10", "--json"],
    "fresnel": ["--angle", "0,45,89", "--json"],
    "params": ["--water-type", "IB", "--wavelengths", "450,550", "--csv", "p.csv",
               "--overwrite", "--json"],
    "surface": [*_SMALL_SEA, "--json"],
    "mesh": ["--out", "m.vtk", "--overwrite", *_SMALL_SEA, "--json"],
    "sun": [*_SUN_TIME, "--wavelengths", "450,550", "--json"],
    "sky": ["--sun-elevation", "30", "--sun-azimuth", "180", "--turbidity", "3", "--wavelengths",
            "3", "--out", "sky.png", "--width", "16", "--overwrite", "--json"],
    "render": ["small.toml", "--width", "8", "--height", "6", "--quality", "draft",
               "--out", "r.npy", "--overwrite", "--json", "--quiet"],
    "presets": ["--json"],
    "sweep": ["sweep.toml", "--out", "sw", "--quiet", "--json"],
    "validate": ["--out", "report", "--quiet", "--json"],
    "figures": ["--out", "figs", "--only", "fig6", "--width", "8", "--height", "6", "--quality",
                "draft", "--overwrite", "--quiet", "--json"],
}
#: The sweep of BASE["sweep"]: one point of the small scene.
SMALL_SWEEP = 'base = "small.toml"\n[axes]\n"wind.speed_m_s" = [5.0]\n'
#: Options that only act together with others get their own base.
CONTEXT: dict[tuple[str, str], list[str]] = {
    ("spectrum", "hs_m"): ["--model", "jonswap-hs-tp", "--hs", "2", "--tp", "8", "--json"],
    ("spectrum", "tp_s"): ["--model", "jonswap-hs-tp", "--hs", "2", "--tp", "8", "--json"],
    ("spectrum", "depth_m"): BASE["spectrum"],
    ("foam", "water_temperature_c"): ["--water-temperature", "15", "--air-temperature", "15",
                                      "--json"],
    ("foam", "air_temperature_c"): ["--water-temperature", "15", "--air-temperature", "15",
                                    "--json"],
    ("fresnel", "n1"): ["--n1", "1", "--n2", "1.33", "--json"],
    ("fresnel", "n2"): ["--n1", "1", "--n2", "1.33", "--json"],
    **{(cmd, n): [*BASE[cmd], "--water-temperature", "15", "--air-temperature", "15"]
       for cmd in ("spectrum", "surface", "mesh")
       for n in ("water_temperature_c", "air_temperature_c")},
    ("params", "turbidity"): ["--turbidity", "0.5", "--wavelengths", "450,550", "--json"],
    ("sun", "elevation_deg"): ["--sun-elevation", "30", "--sun-azimuth", "180", "--json"],
    ("sun", "azimuth_deg"): ["--sun-elevation", "30", "--sun-azimuth", "180", "--json"],
    **{("sky", n): [*_SUN_TIME, "--turbidity", "3", "--wavelengths", "3", "--json"]
       for n in ("time", "latitude", "longitude")},
    ("mesh", "preset_name"): ["--out", "m.vtk", "--overwrite", "--json"],
    ("render", "preset_name"): BASE["render"][1:],
}


def _command(name: str) -> click.Command:
    return main.get_command(click.Context(main), name)


def _swept_options():
    """(command, option, values) for every non-flag, non-exempt option of every command."""
    for name in sorted(COMMANDS):
        for p in _command(name).params:
            if not isinstance(p, click.Option) or p.is_flag or p.count:
                continue
            if isinstance(p.type, EXEMPT_TYPES):
                continue
            yield name, p, VALUES_BY_TYPE.get(type(p.type))


def _with_option(args: list[str], opt: click.Option, value: str) -> list[str]:
    spellings = set(opt.opts) | set(opt.secondary_opts)
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
            continue
        if a in spellings:
            skip = True
            continue
        out.append(a)
    return out + [opt.opts[0], value]


def _cases():
    for name, p, values in _swept_options():
        for v in values or ():
            yield pytest.param(name, p.name, v, id=f"{name}-{p.opts[0]}={v!r}")


def test_every_option_is_swept_or_exempt():
    """A new option with a type the sweep does not know fails here (add it to the table)."""
    unknown = [f"{name} {p.opts[0]}: {type(p.type).__name__}" for name, p, values in
               _swept_options() if values is None]
    assert not unknown, f"options the hostile-input sweep does not cover: {unknown}"
    assert set(BASE) == set(COMMANDS), "every command needs a base invocation in BASE"


# --------------------------------------------------------------------------- checks
def _non_finite_paths(obj, path="$"):
    """JSON paths of the NaN/inf floats in a document before it is encoded."""
    if isinstance(obj, dict):
        return [q for k, v in obj.items() for q in _non_finite_paths(v, f"{path}.{k}")]
    if isinstance(obj, (list, tuple)):
        return [q for i, v in enumerate(obj) for q in _non_finite_paths(v, f"{path}[{i}]")]
    if isinstance(obj, np.ndarray):
        return [] if np.all(np.isfinite(obj.astype(float))) else [path]
    if isinstance(obj, (float, np.floating)):
        return [] if math.isfinite(float(obj)) else [path]
    return []


#: JSON keys that may be infinite by meaning (encoded as null): deep water, and the
#: unlimited fetch that ``spectrum --fetch inf`` accepts (a fully developed sea).
ALLOWED_INFINITE = re.compile(r"\.(depth_m|water_depth_m|fetch_m)$")


@pytest.fixture
def strict_json(monkeypatch):
    """Record every non-finite float that reaches the JSON encoder (it writes null)."""
    seen: list[str] = []
    original = _common.to_jsonable
    depth = [0]

    def recording(obj):
        if depth[0] == 0:  # the whole document (to_jsonable recurses through this name)
            seen.extend(p for p in _non_finite_paths(obj) if not ALLOWED_INFINITE.search(p))
        depth[0] += 1
        try:
            return original(obj)
        finally:
            depth[0] -= 1

    monkeypatch.setattr(_common, "to_jsonable", recording)
    return seen


def _number_spellings(x) -> set[str]:
    if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
        return set()
    return {f"{x:g}", repr(x), str(x), repr(float(x))}


def _spellings(value: str, opt: click.Option | None = None) -> set[str]:
    """How an error message may quote the value: as given, as parsed, or one element."""
    out = {value, repr(value), repr(value.strip())}
    for kind in (int, float):
        try:
            out |= _number_spellings(kind(value))
        except ValueError:
            pass
    if opt is not None:  # as the option's type parsed it (-1km -> -1000, -0 -> 0)
        lengths = isinstance(opt.type, (Length, SizeOrAuto))
        parse = Length().convert if lengths else opt.type.convert
        try:
            parsed = parse(value, opt, None)
        except (click.BadParameter, ValueError, TypeError, OverflowError):
            parsed = None
        for x in np.ravel(parsed) if isinstance(parsed, np.ndarray) else [parsed]:
            out |= _number_spellings(x)
    for part in re.split(r"[,:]", value) if re.search(r"[,:]", value) else ():
        out |= {part} if part else set()
    return out


#: What counts as naming the allowed range or values: an interval such as [0, 60] or
#: (0, inf], click's 1<=x<=256, a list of choices, or a comparison with a bound.
_ALLOWED = re.compile(r"[\[(]\s*-?[\w.+-]+\s*,\s*-?[\w.+-]+\s*[\])]|<=x<=|one of|"
                      r"choose from|(at most|at least|below|above|greater than|less than|>=|<=)"
                      r"\s*[^;]*?\d|"
                      r"like \S+|such as|e\.g\.", re.I)
#: Stated ranges, removed before looking for the value in the message.
_RANGES = re.compile(r"[\[(][^\[\]()]*[\])]|\S+<=x<=\S+")
#: For text that is not a number, naming the kind of value wanted also counts.
_KIND = re.compile(r"not a (valid )?(float|integer|number|list|length|date|time)", re.I)


_INT_TYPES = (click.types.IntParamType, ResolutionOrAuto)


def _is_number(value: str, opt: click.Option | None = None) -> bool:
    """Whether the value is a number of the kind the option takes (int or float)."""
    try:
        (int if opt is not None and isinstance(opt.type, _INT_TYPES) else float)(value)
    except ValueError:
        return False
    return True


def _check(result, spellings: set[str], is_number: bool, non_finite: list[str],
           tmp_path) -> None:
    text = result.output
    assert "Traceback" not in text, text
    if result.exit_code == 0:
        assert result.exception is None
        assert not non_finite, f"non-finite values reached the JSON output: {non_finite}"
        for csv in tmp_path.glob("*.csv"):
            body = csv.read_text().lower()
            assert "nan" not in body and "inf" not in body, f"{csv.name}: {body[:200]}"
        for npy in tmp_path.glob("*.npy"):
            assert np.all(np.isfinite(np.load(npy))), npy.name
        for mesh in tmp_path.glob("*.vt?"):
            import pyvista as pv

            m = pv.read(str(mesh))
            assert np.all(np.isfinite(m.points)), mesh.name
            for key in m.point_data.keys():
                assert np.all(np.isfinite(np.asarray(m.point_data[key], dtype=float))), key
        return
    assert result.exit_code == 2, (result.exit_code, repr(result.exception), text)
    errors = [line for line in text.splitlines() if line.startswith("Error")]
    assert len(errors) == 1, text
    # a bad value is one line on stderr: no click usage block (issue 14), nothing on stdout
    assert "Usage:" not in text and "Try '" not in text, text
    assert result.stderr.strip() == errors[0] and result.stdout == "", text
    line = errors[0]
    # the value, as a token of its own, outside the stated range ("0" in "[0, 60]" is not it)
    bare = _RANGES.sub(" ", line)
    assert any(re.search(rf"(?<![\w.+-]){re.escape(s)}(?![\w.+-])",
                         line if s[:1] in "[(" else bare) for s in spellings), (
        f"value ({spellings}) not named: {line}")
    if is_number:  # nan and inf included: the allowed range or values
        assert _ALLOWED.search(line), f"no allowed range or values: {line}"
    else:  # text: naming the kind of value wanted is enough
        assert _ALLOWED.search(line) or _KIND.search(line), f"nothing on what is allowed: {line}"


@pytest.mark.parametrize("command, option, value", list(_cases()))
def test_hostile_option(command, option, value, tmp_path, monkeypatch, strict_json):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "small.toml").write_text(_scene_toml())
    (tmp_path / "sweep.toml").write_text(SMALL_SWEEP)
    opt = next(p for p in _command(command).params if p.name == option)
    args = _with_option(CONTEXT.get((command, option), BASE[command]), opt, value)
    result = CliRunner().invoke(main, [command, *args])
    _check(result, _spellings(value, opt), _is_number(value, opt), strict_json, tmp_path)


# --------------------------------------------------------------------------- scenes
#: Hostile values as TOML: the same set (text, empty, a list, hex included), and for
#: fields that take floats the finite extremes.
TOML_HOSTILE = {"nan": "nan", "inf": "inf", "-inf": "-inf", "-1": "-1", "0": "0",
                "1e400": "1e400", "-0": "-0.0", "1e-320": "1e-320", "abc": '"abc"', "": '""',
                "1,2": "[1, 2]", "0x10": "0x10", "1e300": "1e300", "-1e300": "-1e300",
                "true": "true"}

#: A small scene: 16-cell surface, 8x6 draft image, 3 wavelengths.
BASE_SCENE = {"surface": {"resolution": "16", "size_m": "50.0"},
              "render": {"width": "8", "height": "6", "quality": '"draft"', "wavelengths": "3"}}
#: Fields that act only with others (the alternative form of a section).
SCENE_CONTEXT = {
    "water.turbidity": {"water": {}},
    "sky.latitude_deg": {"sky": {"time": '"2026-06-21T20:00:00Z"', "latitude_deg": "42.94",
                                 "longitude_deg": "-122.1"}},
    "sky.longitude_deg": {"sky": {"time": '"2026-06-21T20:00:00Z"', "latitude_deg": "42.94",
                                  "longitude_deg": "-122.1"}},
    "sky.luminance_cd_m2": {"sky": {"model": '"constant"'}},
    "camera.position_m": {"camera": {}},
    "camera.look_at_m": {"camera": {"look_at_m": "[0.0, 100.0, 0.0]"}},
}
#: A vector field is swept through each component and as a whole.
VECTOR_DEFAULT = {"camera.position_m": ["0.0", "0.0", "10.0"],
                  "camera.look_at_m": ["0.0", "100.0", "0.0"]}


def _numeric_kind(hint) -> str | None:
    args = [a for a in typing.get_args(hint) if a is not type(None)] or [hint]
    if len(args) != 1:
        return None
    t = args[0]
    if t in (int, float):
        return t.__name__
    if typing.get_origin(t) is tuple and all(a in (int, float) for a in typing.get_args(t)):
        return "vector"
    return None


def _scene_fields():
    for section, cls in scene_mod._SECTIONS.items():
        for name, hint in typing.get_type_hints(cls).items():
            kind = _numeric_kind(hint)
            if kind is not None:
                yield f"{section}.{name}", kind


def _scene_cases():
    for field_name, kind in _scene_fields():
        values = list(TOML_HOSTILE)
        if kind == "vector":
            for i in range(3):
                for v in values:
                    yield pytest.param(field_name, i, v, id=f"{field_name}[{i}]={v!r}")
            yield pytest.param(field_name, None, "0", id=f"{field_name}=0")
            yield pytest.param(field_name, None, "abc", id=f"{field_name}='abc'")
        else:
            for v in values:
                yield pytest.param(field_name, None, v, id=f"{field_name}={v!r}")


#: Scene field types that are not numbers (checked by their own tests: choices, times).
_NON_NUMERIC_HINTS = (str, bool, dict, str | None, dict[str, str])


def test_scene_fields_found():
    """The introspection sees the scene's numeric fields; a field of a new type fails here."""
    for section, cls in scene_mod._SECTIONS.items():
        for name, hint in typing.get_type_hints(cls).items():
            assert _numeric_kind(hint) is not None or hint in _NON_NUMERIC_HINTS, (
                f"{section}.{name}: type {hint} is neither swept nor known to be non-numeric")
    names = {n for n, _ in _scene_fields()}
    assert {"wind.speed_m_s", "water.depth_m", "sky.sun_elevation_deg", "surface.resolution",
            "camera.position_m", "render.exposure_ev100"} <= names
    assert len(names) >= 16


def _scene_toml(field_name: str | None = None, component: int | None = None,
                value: str | None = None) -> str:
    """The small scene, with one field set to a hostile value if one is named."""
    doc = {s: dict(t) for s, t in BASE_SCENE.items()}
    if field_name is not None:
        section, key = field_name.split(".")
        for s, t in SCENE_CONTEXT.get(field_name, {}).items():
            doc.setdefault(s, {}).update(t)
        toml_value = TOML_HOSTILE[value]
        if component is not None:
            vec = list(VECTOR_DEFAULT[field_name])
            vec[component] = toml_value
            toml_value = "[" + ", ".join(vec) + "]"
        doc.setdefault(section, {})[key] = toml_value
    return "\n".join(f"[{s}]\n" + "\n".join(f"{k} = {v}" for k, v in t.items()) + "\n"
                     for s, t in doc.items())


@pytest.mark.parametrize("field_name, component, value", list(_scene_cases()))
def test_hostile_scene_field(field_name, component, value, tmp_path, monkeypatch, strict_json):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "scene.toml").write_text(_scene_toml(field_name, component, value))
    result = CliRunner().invoke(main, ["render", "scene.toml", "--out", "r.npy", "--overwrite",
                                       "--json", "--quiet"])
    parsed = tomllib.loads(f"x = {TOML_HOSTILE[value]}")["x"]
    spellings = {repr(parsed), str(parsed)} | _number_spellings(parsed)
    if result.exit_code == 2:
        assert field_name in result.output, result.output
    _check(result, spellings, bool(_number_spellings(parsed)), strict_json, tmp_path)


def test_numeric_backstop_names_the_options():
    """An overflow no range check caught ends as one Error line naming the options given."""

    @click.command()
    @click.option("--x", type=float)
    @_common.library_errors
    def square(x):
        click.echo(str(np.float64(x) ** 2))

    result = CliRunner().invoke(square, ["--x", "1e300"])
    assert result.exit_code == 2 and "Traceback" not in result.output
    errors = [line for line in result.output.splitlines() if line.startswith("Error")]
    assert len(errors) == 1 and "--x 1e+300" in errors[0] and "overflow" in errors[0]
