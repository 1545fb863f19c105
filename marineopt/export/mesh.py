"""Write a synthesised ocean surface as a mesh file (PyVista / trimesh writers).

The format follows the file extension:

========  =========  ===================================================
suffix    writer     what is stored per vertex
========  =========  ===================================================
``.vts``  PyVista    StructuredGrid (XML): height, slope (2), normal (3), foam
``.vtk``  PyVista    StructuredGrid (legacy): the same arrays
``.vtp``  PyVista    PolyData of quads (XML): the same arrays
``.ply``  trimesh    triangles; normals; height, slope_x, slope_y, foam properties
``.obj``  trimesh    triangles; normals (OBJ has no custom vertex data)
``.stl``  trimesh    triangles only (STL stores facets, no vertex data)
``.glb``  trimesh    triangles; normals (glTF binary, **Y up**, see below)
========  =========  ===================================================

Vertices are the displaced surface points ``(x0 + D_x, y0 + D_y, eta)`` of the
``N x N`` grid (x east, y north, z up, metres), ``N^2`` of them, row-major with x
fastest; the patch is not closed (no periodic wrap faces). Every format but GLB
stores these axes as they are (z up). glTF 2.0 fixes its own frame (specification
section 3.4: right-handed, +Y up, metres), so a GLB holds them rotated, positions and
normals alike: east -> +X, up -> +Y, north -> -Z, i.e. ``(x, y, z) -> (x, z, -y)``
(a rotation, so the triangles still face up). PyVista and trimesh are imported
inside the functions, so importing this module is cheap. Files are written
atomically and never replace an existing file unless ``overwrite=True``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from marineopt._io import atomic_path, check_writable

__all__ = ["MESH_FORMATS", "grid_faces", "mesh_format", "numbered_paths", "write_surface_mesh"]

#: suffix -> writer library
MESH_FORMATS: dict[str, str] = {
    ".vtk": "pyvista",
    ".vts": "pyvista",
    ".vtp": "pyvista",
    ".ply": "trimesh",
    ".obj": "trimesh",
    ".stl": "trimesh",
    ".glb": "trimesh",
}


def mesh_format(path: str | os.PathLike) -> str:
    """The lower-case suffix of ``path`` if it is a supported mesh format, else ValueError."""
    suffix = Path(path).suffix.lower()
    if suffix not in MESH_FORMATS:
        raise ValueError(
            f"unsupported mesh format {suffix or '(no suffix)'!r} for {os.fspath(path)!r}; "
            f"use one of {', '.join(MESH_FORMATS)}")
    return suffix


def numbered_paths(path: str | os.PathLike, count: int) -> list[Path]:
    """``surf.vtk`` -> ``surf_0000.vtk, surf_0001.vtk, ...`` (at least 4 digits)."""
    p = Path(path)
    digits = max(4, len(str(max(count - 1, 0))))
    return [p.with_name(f"{p.stem}_{i:0{digits}d}{p.suffix}") for i in range(count)]


def grid_faces(mx: int, my: int | None = None) -> np.ndarray:
    """Two counter-clockwise (seen from +z) triangles per cell of an mx x my vertex grid.

    Vertex ``(iy, ix)`` has index ``iy * mx + ix``; returns ``(2 (mx-1)(my-1), 3)`` int64,
    the cells split along the (i, j)-(i+1, j+1) diagonal.
    """
    my = mx if my is None else my
    iy, ix = np.meshgrid(np.arange(my - 1), np.arange(mx - 1), indexing="ij")
    a = (iy * mx + ix).ravel()
    b = a + 1
    c = a + mx + 1
    d = a + mx
    return np.concatenate([np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)])


#: glTF axes from ours, ``v_gltf = _GLTF_FROM_ENU @ v``: east -> +X, up -> +Y,
#: north -> -Z (glTF 2.0 specification, section 3.4; a proper rotation, det = +1).
_GLTF_FROM_ENU = np.array([[1.0, 0.0, 0.0],
                          [0.0, 0.0, 1.0],
                          [0.0, -1.0, 0.0]])


def _point_arrays(sample, foam):
    n = sample.resolution
    pts = np.asarray(sample.positions, dtype=np.float64).reshape(n * n, 3)
    height = np.asarray(sample.height, dtype=np.float64).ravel()
    slope = np.stack([np.asarray(sample.slope_x, dtype=np.float64).ravel(),
                      np.asarray(sample.slope_y, dtype=np.float64).ravel()], axis=1)
    normals = np.asarray(sample.normals(), dtype=np.float64).reshape(n * n, 3)
    if foam is None:
        foam_arr = None
    else:
        foam_arr = np.asarray(foam)
        if foam_arr.shape != (n, n):
            raise ValueError(f"foam must have the grid's shape ({n}, {n}) (got {foam_arr.shape})")
        # a mask as 0/1 bytes; a foam cover (the scene's, in [0, 1]) as float32
        foam_arr = (foam_arr.astype(np.uint8) if foam_arr.dtype == bool
                    else np.clip(foam_arr, 0.0, 1.0).astype(np.float32)).ravel()
    return pts, height, slope, normals, foam_arr


def _write_pyvista(tmp: Path, suffix: str, n, pts, height, slope, normals, foam) -> None:
    import pyvista as pv

    if suffix == ".vtp":
        iy, ix = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
        a = (iy * n + ix).ravel()
        quads = np.stack([np.full_like(a, 4), a, a + 1, a + n + 1, a + n], axis=1)
        mesh = pv.PolyData(pts, quads.ravel())
    else:
        mesh = pv.StructuredGrid()
        mesh.points = pts
        mesh.dimensions = (n, n, 1)  # x fastest, then y: the row-major [iy, ix] order
    mesh.point_data["height"] = height
    mesh.point_data["slope"] = slope
    mesh.point_data["normal"] = normals
    if foam is not None:
        mesh.point_data["foam"] = foam
    mesh.save(str(tmp), binary=True)


def _write_trimesh(tmp: Path, suffix: str, n, pts, height, slope, normals, foam) -> None:
    import trimesh

    if suffix == ".glb":  # glTF is Y up: rotate positions and normals alike
        pts, normals = pts @ _GLTF_FROM_ENU.T, normals @ _GLTF_FROM_ENU.T
    mesh = trimesh.Trimesh(vertices=pts, faces=grid_faces(n), vertex_normals=normals,
                           process=False)
    if suffix == ".ply":
        mesh.vertex_attributes["height"] = height
        mesh.vertex_attributes["slope_x"] = slope[:, 0]
        mesh.vertex_attributes["slope_y"] = slope[:, 1]
        if foam is not None:
            mesh.vertex_attributes["foam"] = foam
        data = trimesh.exchange.ply.export_ply(mesh, encoding="binary", vertex_normal=True)
        tmp.write_bytes(data)
    elif suffix == ".obj":
        text = trimesh.exchange.obj.export_obj(mesh, include_normals=True, include_color=False,
                                               include_texture=False)
        tmp.write_text(text, encoding="utf-8")
    elif suffix == ".stl":
        tmp.write_bytes(trimesh.exchange.stl.export_stl(mesh))
    else:  # .glb
        tmp.write_bytes(trimesh.exchange.gltf.export_glb(trimesh.Scene(mesh),
                                                          include_normals=True))


def write_surface_mesh(surface_sample, path: str | os.PathLike, *, foam=None,
                       overwrite: bool = False, parents: bool = False) -> Path:
    """Write one surface sample as a mesh; the format follows the file extension.

    Parameters
    ----------
    surface_sample : marineopt.waves.synthesis.SurfaceSample
        The surface at one time (heights and displacements in [m]).
    path : path-like
        Output file: ``.vtk``, ``.vts``, ``.vtp`` (PyVista) or ``.ply``, ``.obj``,
        ``.stl``, ``.glb`` (trimesh). GLB is Y up (glTF's frame), the others z up.
    foam : ndarray, optional
        Foam on the grid ``(N, N)``, where the format allows (VTK formats, PLY): a
        bool mask as a 0/1 vertex array, or a foam cover in [0, 1] (a scene's) as
        float32.
    overwrite : bool
        Replace an existing file (else :class:`marineopt._io.OutputExistsError`).
    parents : bool
        Create missing directories (for a sequence); else a missing directory is an
        error (:class:`marineopt._io.OutputDirectoryError`).

    Returns
    -------
    Path
        The written file.
    """
    suffix = mesh_format(path)
    check_writable(path, overwrite=overwrite, parents=parents)
    n = surface_sample.resolution
    arrays = _point_arrays(surface_sample, foam)
    writer = _write_pyvista if MESH_FORMATS[suffix] == "pyvista" else _write_trimesh
    with atomic_path(path, overwrite=overwrite, parents=parents) as tmp:
        writer(tmp, suffix, n, *arrays)
    return Path(path)
