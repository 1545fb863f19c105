"""``marineopt figures``: the figure definitions, their captions and the sheets written.

Definitions are data (``marineopt/figures/*.toml``); these tests check that each resolves
to valid scenes with its overrides applied, that captions are made from the resolved
scenes (so they cannot disagree with what is rendered), and that the command writes the
sheets atomically, only those asked for, never replacing one without ``--overwrite``.
Renders run at thumbnail size (16x9, draft).
"""

from __future__ import annotations

import json
import math
import tomllib
from importlib import resources

import numpy as np
import pytest
from click.testing import CliRunner

from marineopt.cli.main import main
from marineopt.figures import definitions
from marineopt.figures.definitions import (FIGURES, caption_items, format_parameter,
                                           load_figure, panel_size, parameter_value)
from marineopt.render.scene import Scene, SceneError, parse_scene, preset, scene_to_toml

TINY = ["--width", "16", "--height", "9", "--quality", "draft"]


def _definitions_on_disk() -> set[str]:
    files = resources.files("marineopt.figures").iterdir()
    return {f.name[:-5] for f in files if f.name.endswith(".toml")}


def test_every_definition_file_is_a_listed_figure():
    assert _definitions_on_disk() == set(FIGURES)


@pytest.mark.parametrize("name", list(FIGURES))
def test_definition_resolves_to_valid_scenes(name):
    """Each panel: a Scene whose overrides took effect, which a scene file reproduces."""
    fig = load_figure(name)
    assert fig.panels and 1 <= fig.columns <= len(fig.panels)
    assert len({p.name for p in fig.panels}) == len(fig.panels), "panel names repeat"
    for p in fig.panels:
        assert isinstance(p.scene, Scene)
        assert (p.scene.render.width, p.scene.render.height) == definitions.PANEL_SIZE_PX
        for path, value in p.overrides.items():
            got = parameter_value(p.scene, path)
            assert got == value or (isinstance(value, float) and math.isinf(value)
                                    and math.isinf(got)), (p.name, path)
        # what `render` reads from a file: the dumped scene parses back to the same scene
        again = parse_scene(tomllib.loads(scene_to_toml(p.scene)), name=p.scene.name)
        assert again == p.scene
        # and every field the overrides leave alone is the preset's
        base = preset(p.preset)
        for section in ("wind", "water", "sky", "camera", "temperatures", "surface"):
            for key, value in vars(getattr(base, section)).items():
                path = f"{section}.{key}"
                if path not in p.overrides:
                    assert parameter_value(p.scene, path) == value, (p.name, path)


def test_storm_panel_is_the_storm_preset_and_hazy_is_preetham_turbidity():
    fig = load_figure("fig4")
    panels = {p.name: p for p in fig.panels}
    storm = preset("storm")
    assert panels["storm"].preset == "storm" and panels["storm"].overrides == {}
    assert panels["storm"].scene.sky == storm.sky and panels["storm"].scene.wind == storm.wind
    hazy, clear = panels["hazy"].scene, panels["clear"].scene
    assert hazy.sky.model == clear.sky.model == "preetham"
    assert hazy.sky.atmospheric_turbidity > clear.sky.atmospheric_turbidity
    # one scene: only the atmosphere (sky, wind) differs between the panels
    for p in panels.values():
        assert p.scene.camera == storm.camera and p.scene.water == storm.water


def test_panel_size_keeps_the_aspect_when_one_side_is_given():
    assert panel_size() == definitions.PANEL_SIZE_PX
    assert panel_size(16, 9) == (16, 9)
    assert panel_size(width=240) == (240, 135)
    assert panel_size(height=54) == (96, 54)


# --------------------------------------------------------------------------- captions
def _fake(monkeypatch, spec: dict) -> None:
    """Make figure ``fig6`` resolve to ``spec`` (a definition as parsed from TOML)."""
    monkeypatch.setattr(definitions, "figure_definition", lambda name: spec)


def test_captions_come_from_the_resolved_scene(monkeypatch):
    """A value set in the definition appears in the caption as the scene has it; the
    derived whitecap coverage is Monahan's eq. (2), computed here from the paper."""
    _fake(monkeypatch, {
        "title": "t", "preset": "storm",
        "caption": ["water.depth_m", "wind.speed_m_s", "derived.whitecap_coverage"],
        "panel": [{"name": "a", "set": {"water": {"depth_m": 7.25}}},
                  {"name": "b", "set": {"wind": {"speed_m_s": 12.5}}}]})
    fig = load_figure("fig6")
    per_panel, common = caption_items(fig)
    assert "depth 7.25 m" in per_panel[0]
    assert "deep water (no bottom)" in per_panel[1]
    assert "wind 18 m/s" in per_panel[0] and "wind 12.5 m/s" in per_panel[1]
    assert common == []
    # paper eq. (2): f = 1.59e-5 U^2.55 exp(0.0861 (Tw - Ta)), storm preset Tw 12, Ta 8 deg C
    for k, u in enumerate((18.0, 12.5)):
        f = 1.59e-5 * u ** 2.55 * math.exp(0.0861 * (12.0 - 8.0))
        assert f"whitecaps {100 * f:.3g} %" in per_panel[k]


def test_shared_caption_fields_go_to_the_footer(monkeypatch):
    _fake(monkeypatch, {
        "title": "t", "preset": "tropical", "caption": ["water.type", "water.depth_m"],
        "panel": [{"name": "a", "set": {"water": {"depth_m": 1.0}}},
                  {"name": "b", "set": {"water": {"depth_m": 2.0}}}]})
    per_panel, common = caption_items(load_figure("fig6"))
    assert common == ["Jerlov I"]
    assert per_panel == [["depth 1 m"], ["depth 2 m"]]


@pytest.mark.parametrize("name", list(FIGURES))
def test_every_caption_field_is_shown_with_the_scene_value(name):
    fig = load_figure(name)
    per_panel, common = caption_items(fig)
    for p, items in zip(fig.panels, per_panel):
        for path in fig.caption:
            text = format_parameter(path, parameter_value(p.scene, path))
            assert text in items or text in common, (p.name, path, text)


def test_a_bad_override_names_figure_panel_field_and_range(monkeypatch):
    _fake(monkeypatch, {"preset": "ocean",
                        "panel": [{"name": "x", "set": {"wind": {"speed_m_s": 99.0}}}]})
    with pytest.raises(SceneError, match=r"figure fig6, panel x: wind.speed_m_s = 99 .*\[0, 40\]"):
        load_figure("fig6")
    _fake(monkeypatch, {"preset": "ocean", "panel": [{"name": "x", "sett": {}}]})
    with pytest.raises(ValueError, match="sett is not a known key"):
        load_figure("fig6")
    _fake(monkeypatch, {"preset": "ocean", "caption": ["derived.nope"],
                        "panel": [{"name": "x"}]})
    with pytest.raises(ValueError, match="derived.nope"):
        load_figure("fig6")


# --------------------------------------------------------------------------- the command
def _run(args):
    return CliRunner().invoke(main, ["figures", *args])


def test_only_writes_just_that_figure(tmp_path):
    out = tmp_path / "figs"
    r = _run(["--out", str(out), "--only", "fig6", *TINY, "--json", "--quiet"])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == ["fig6.png"]
    doc = json.loads(r.stdout)
    (fig,) = doc["figures"]
    assert fig["name"] == "fig6" and fig["output"] == str(out / "fig6.png")
    (panel,) = fig["panels"]
    scene = load_figure("fig6").panels[0].scene
    assert panel["parameters"]["water.type"] == scene.water.type
    assert panel["parameters"]["water.depth_m"] == scene.water.depth_m
    assert panel["parameters"]["derived.sun_elevation_deg"] == pytest.approx(
        scene.sky.sun_angles_deg()[0], abs=0)
    assert (panel["width_px"], panel["height_px"], panel["quality"]) == (16, 9, "draft")


def test_tiny_end_to_end_writes_every_sheet_and_refuses_to_overwrite(tmp_path):
    import matplotlib.image

    out = tmp_path / "figs"
    r = _run(["--out", str(out), *TINY, "--json", "--quiet"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert [f["name"] for f in doc["figures"]] == list(FIGURES)
    for f in doc["figures"]:
        img = matplotlib.image.imread(f["output"])
        assert img.ndim == 3 and np.isfinite(img).all()
        # a sheet is taller than a panel row and holds its captions
        assert img.shape[0] > 9 * (-(-len(f["panels"]) // 3)) + 40
        for p in f["panels"]:
            assert p["caption"] and p["seconds_render"] >= 0.0
    shared = [p["exposure_key_cd_m2"] for p in doc["figures"][1]["panels"]]  # fig3: shared
    assert len(set(shared)) == 1
    own = [p["exposure_key_cd_m2"] for p in doc["figures"][2]["panels"]]  # fig4: per panel
    assert len(set(own)) == len(own)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    again = _run(["--out", str(out), "--only", "fig4,fig6", *TINY, "--quiet"])
    assert again.exit_code == 2
    assert again.stderr.strip().startswith("Error:") and "--overwrite" in again.stderr
    assert "fig4.png exists" in again.stderr
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    # same code and arguments, same bytes (no time stamp in the PNG)
    r = _run(["--out", str(out), "--only", "fig6", *TINY, "--overwrite", "--quiet"])
    assert r.exit_code == 0, r.output
    assert (out / "fig6.png").read_bytes() == before["fig6.png"]
    assert sorted(p.name for p in out.iterdir()) == sorted(before), "a temporary file left"


def test_list_and_bad_names():
    r = _run(["--list", "--json"])
    assert r.exit_code == 0
    assert [f["name"] for f in json.loads(r.stdout)["figures"]] == list(FIGURES)
    r = _run(["--out", "x", "--only", "fig5"])
    assert r.exit_code == 2
    assert r.stderr.strip() == ("Error: --only fig5: not a figure, allowed one of "
                                + ", ".join(FIGURES))
    r = _run(["--only", "fig6"])
    assert r.exit_code == 2 and "--out" in r.stderr


def test_out_that_is_a_file_is_refused(tmp_path):
    f = tmp_path / "afile"
    f.write_text("keep")
    r = _run(["--out", str(f), "--only", "fig6", *TINY, "--quiet"])
    assert r.exit_code == 2 and "is a file" in r.stderr and r.stderr.count("\n") == 1
    assert f.read_text() == "keep"


def test_a_dumped_panel_scene_renders_as_the_panel(tmp_path):
    """--dump-scene gives the panel's scene as a file `render` reads: same pixels."""
    from marineopt.render.renderer import render_scene

    r = _run(["--dump-scene", "fig4/storm", *TINY])
    assert r.exit_code == 0, r.output
    (tmp_path / "storm.toml").write_text(r.stdout)
    out = tmp_path / "storm.npy"
    r = CliRunner().invoke(main, ["render", str(tmp_path / "storm.toml"), "--out", str(out),
                                  "--quiet"])
    assert r.exit_code == 0, r.output
    panel = {p.name: p for p in load_figure("fig4", width=16, height=9,
                                            quality="draft").panels}["storm"]
    np.testing.assert_array_equal(np.load(out), render_scene(panel.scene).xyz)
    r = _run(["--dump-scene", "fig4/nope"])
    assert r.exit_code == 2 and "fig4/storm" in r.stderr


def test_progress_is_called_once_per_panel(tmp_path):
    from marineopt.figures import write_figures

    seen = []
    (res,) = write_figures(tmp_path, only=["fig6"], width=16, height=9, quality="draft",
                           progress=lambda p: seen.append(p.name))
    assert seen == [p.name for p in res.figure.panels] == ["crater-lake"]
