"""Image output: 8-bit sRGB PNG (default), 16-bit PNG, linear XYZ ``.npy``.

Every writer goes through :func:`marineopt._io.atomic_path`: the file appears
complete or not at all, and an existing file is replaced only with
``overwrite=True``. The bytes depend only on the pixels (no time stamps), so
the same scene and seed give the same file.

The 8-bit PNG is written by Pillow (matplotlib's image backend). Pillow has no
16-bit RGB PNG mode, so 16-bit PNGs use a minimal writer over :mod:`zlib`
(PNG specification, ISO/IEC 15948:2004: signature, IHDR, one IDAT with filter
type 0 on every row, IEND).
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from marineopt._io import write_bytes_atomic

__all__ = ["FORMATS", "image_bytes", "png16_bytes", "write_image", "output_format"]

#: Output formats: name -> description.
FORMATS = {
    "png": "8-bit sRGB PNG",
    "png16": "16-bit sRGB PNG",
    "npy": "linear CIE XYZ, float32 (H, W, 3), Y in cd m^-2",
}


def _chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def png16_bytes(rgb16: np.ndarray) -> bytes:
    """A 16-bit RGB PNG file's bytes from an (H, W, 3) uint16 array."""
    a = np.asarray(rgb16)
    if a.ndim != 3 or a.shape[2] != 3 or a.dtype != np.uint16:
        raise ValueError(f"need an (H, W, 3) uint16 array, got {a.shape} {a.dtype}")
    h, w, _ = a.shape
    rows = a.astype(">u2").reshape(h, w * 6 // 2).view(np.uint8).reshape(h, w * 6)
    raw = np.concatenate([np.zeros((h, 1), np.uint8), rows], axis=1).tobytes()
    ihdr = struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0)
    srgb = b"\x00"  # sRGB chunk, rendering intent 0 (perceptual)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", ihdr) + _chunk(b"sRGB", srgb)
            + _chunk(b"IDAT", zlib.compress(raw, 6)) + _chunk(b"IEND", b""))


def output_format(path: str | Path, bit_depth: int = 8) -> str:
    """The format for ``path``: ``npy`` by extension, else PNG of ``bit_depth`` 8 or 16."""
    suffix = Path(path).suffix.lower()
    if suffix == ".npy":
        return "npy"
    if suffix != ".png":
        raise ValueError(f"output {path}: the extension must be .png or .npy")
    if bit_depth not in (8, 16):
        raise ValueError(f"bit depth {bit_depth} is not 8 or 16")
    return "png" if bit_depth == 8 else "png16"


def image_bytes(fmt: str, *, xyz: np.ndarray, srgb: np.ndarray | None = None) -> bytes:
    """The bytes of an image file of format ``fmt`` (:func:`output_format`): what
    :func:`write_image` writes (a Dask worker returns them to the client, which writes).

    ``xyz`` absolute linear XYZ [cd m^-2] (``npy``: float32); ``srgb`` encoded sRGB in
    [0, 1] (required for PNG).
    """
    import io

    from marineopt.spectral import quantize

    if fmt == "npy":
        buf = io.BytesIO()
        np.save(buf, np.asarray(xyz, dtype=np.float32), allow_pickle=False)
        return buf.getvalue()
    if srgb is None:
        raise ValueError("srgb is required for PNG output")
    bits = 16 if fmt == "png16" else 8
    q = np.empty(np.shape(srgb), dtype=np.uint16 if bits == 16 else np.uint8)
    for r0 in range(0, q.shape[0], 128):  # in bands: bounded float64 temporaries
        q[r0:r0 + 128] = quantize(srgb[r0:r0 + 128], bits=bits)
    if fmt == "png16":
        return png16_bytes(q)
    from PIL import Image  # matplotlib's image backend

    buf = io.BytesIO()
    Image.fromarray(q, "RGB").save(buf, format="PNG", optimize=False)
    return buf.getvalue()


def write_image(path: str | Path, *, xyz: np.ndarray, srgb: np.ndarray | None = None,
                bit_depth: int = 8, overwrite: bool = False, parents: bool = False) -> Path:
    """Write a rendered frame atomically (:func:`image_bytes`).

    Parameters
    ----------
    path : path
        ``.png`` or ``.npy``.
    xyz : (H, W, 3) ndarray
        Absolute linear XYZ (written as float32 for ``.npy``). [cd m^-2]
    srgb : (H, W, 3) ndarray, optional
        Encoded sRGB in [0, 1] (required for PNG).
    bit_depth : {8, 16}
    overwrite : bool
    parents : bool
        Create the directory (a sequence's).

    Returns
    -------
    Path
    """
    data = image_bytes(output_format(path, bit_depth), xyz=xyz, srgb=srgb)
    write_bytes_atomic(path, data, overwrite=overwrite, parents=parents)
    return Path(path)
