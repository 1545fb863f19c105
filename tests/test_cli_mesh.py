"""``marineopt mesh`` (CliRunner): formats, sequences, scenes, no silent overwrite."""

from __future__ import annotations

import json

import numpy as np
import pytest
import pyvista as pv
import trimesh

from marineopt.cli.main import main


BASE = ["--wind-speed", "8", "--fetch", "50km", "--size", "100", "--resolution", "16"]

SCENE = """
[wind]
speed_m_s = 8.0
fetch_m = 50000.0

[surface]
size_m = 100.0
resolution = 16
seed = 3
time_s = 1.5
"""


def test_single_mesh_loads_back(runner, tmp_path):
    out = tmp_path / "surf.vts"
    result = runner.invoke(main, ["mesh", "-o", str(out), *BASE, "--choppiness", "0.5"])
    assert result.exit_code == 0, result.output
    m = pv.read(str(out))
    assert m.n_points == 256
    assert {"height", "slope", "normal", "foam"} <= set(m.point_data.keys())


def test_frames_write_a_numbered_sequence(runner, tmp_path):
    out = tmp_path / "f.ply"
    result = runner.invoke(main, ["mesh", "-o", str(out), *BASE, "--frames", "0:1:0.5",
                                  "--json"])
    assert result.exit_code == 0, result.output
    rec = json.loads(result.stdout)
    names = [p.split("/")[-1] for p in rec["files"]]
    assert names == ["f_0000.ply", "f_0001.ply", "f_0002.ply"]
    assert rec["times_s"] == [0.0, 0.5, 1.0] and rec["vertices"] == 256
    z = [trimesh.load(str(tmp_path / n), force="mesh").vertices[:, 2] for n in names]
    assert all(len(v) == 256 for v in z)
    assert not np.allclose(z[0], z[1])  # the surface moves between frames


def test_sequence_is_all_or_nothing_and_never_overwrites(runner, tmp_path):
    (tmp_path / "f_0001.vtk").write_text("keep")
    result = runner.invoke(main, ["mesh", "-o", str(tmp_path / "f.vtk"), *BASE,
                                  "--frames", "0,1,2"])
    assert result.exit_code == 2 and "exists" in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f_0001.vtk"]
    assert (tmp_path / "f_0001.vtk").read_text() == "keep"
    result = runner.invoke(main, ["mesh", "-o", str(tmp_path / "f.vtk"), *BASE,
                                  "--frames", "0,1,2", "--overwrite"])
    assert result.exit_code == 0
    assert pv.read(str(tmp_path / "f_0001.vtk")).n_points == 256


def test_scene_file_gives_the_render_surface(runner, tmp_path):
    from marineopt.render.scene import load_scene
    from marineopt.render.surface import combined_sample, surface_for_scene

    scene_path = tmp_path / "s.toml"
    scene_path.write_text(SCENE)
    out = tmp_path / "s.obj"
    result = runner.invoke(main, ["mesh", str(scene_path), "-o", str(out)])
    assert result.exit_code == 0, result.output
    surf = surface_for_scene(load_scene(scene_path))
    # the render's surface: cascade 0 and the finer cascades its view plans
    ref = combined_sample(surf.sample, [ds for _, ds in surf.detail]).positions.reshape(-1, 3)
    t = trimesh.load(str(out), force="mesh")
    assert len(t.vertices) == 256
    np.testing.assert_allclose(t.bounds, [ref.min(axis=0), ref.max(axis=0)], atol=1e-5)
    # --time overrides the scene's time
    out2 = tmp_path / "s2.obj"
    assert runner.invoke(main, ["mesh", str(scene_path), "-o", str(out2),
                                "--time", "9"]).exit_code == 0
    assert not np.allclose(trimesh.load(str(out2), force="mesh").vertices, t.vertices)


@pytest.mark.parametrize("args, needle", [
    (["-o", "x.xyz", *BASE], "unsupported mesh format"),
    (["-o", "x.vtk", *BASE, "--resolution", "7"], "Error: --resolution "),
    (["-o", "x.vtk", *BASE, "--time", "1", "--frames", "0:1:1"], "--time or --frames"),
    (["-o", "x.vtk", "--preset", "ocean", "--wind-speed", "3"], "--wind-speed cannot be combined"),
    (["-o", "x.vtk", "--preset", "nope"], "nope"),
    (["-o", "x.vtk", "--frames", "0:-1:1", *BASE], "Error: --frames "),
])
def test_bad_input_exits_2(runner, tmp_path, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(main, ["mesh", *args])
    assert result.exit_code == 2, result.output
    assert needle in result.output and "Traceback" not in result.output
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("flag", ["--out", "-o", "--output"])
def test_out_spellings(runner, tmp_path, flag):
    """``--out`` as on every other command; ``-o`` and ``--output`` still work."""
    out = tmp_path / "surf.vtk"
    result = runner.invoke(main, ["mesh", flag, str(out), *BASE])
    assert result.exit_code == 0, result.output
    assert pv.read(str(out)).n_points == 256
