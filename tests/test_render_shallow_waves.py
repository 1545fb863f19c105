"""The renderer's waves feel the bottom where the water is shallower than half the peak wavelength.

Issue 12: the tropical preset is 4 m deep, yet the renderer used deep-water
dispersion and the deep-water spectrum.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from marineopt.render.scene import preset
from marineopt.render.surface import build_wave_field, scene_sea
from marineopt.render.trace import traced_surface
from marineopt.waves.dispersion import angular_frequency


def test_tropical_preset_uses_tma_and_finite_depth_dispersion():
    scene = preset("tropical")
    assert scene.water.depth_m == 4.0
    sea = scene_sea(scene)
    assert sea.spectrum == "tma" and sea.depth_m == 4.0 and not sea.breaking_limited
    field = build_wave_field(scene)
    assert field.depth_m == 4.0
    deep = build_wave_field(dataclasses.replace(
        scene, water=dataclasses.replace(scene.water, depth_m=math.inf)))
    assert deep.depth_m == math.inf
    # TMA removes energy (phi < 1), and the same wavenumber oscillates more slowly
    assert field.variance_expected_m2 < deep.variance_expected_m2
    k = 2 * math.pi / 14.0  # the peak's deep-water wavelength is ~14 m
    assert float(angular_frequency(k, 4.0)) < float(angular_frequency(k, math.inf))


def test_deep_presets_keep_deep_water_waves():
    for name in ("ocean", "coastal", "crater-lake", "storm", "overcast"):
        assert scene_sea(preset(name)).depth_m == math.inf, name


def test_render_surface_cache_depends_on_depth():
    s = preset("tropical")
    deep_scene = dataclasses.replace(s, water=dataclasses.replace(s.water, depth_m=math.inf))
    shallow = traced_surface(s, waves=True, choppy=False, foam=False)
    deep = traced_surface(deep_scene, waves=True, choppy=False, foam=False)
    assert not np.array_equal(np.asarray(shallow.h_max), np.asarray(deep.h_max))
