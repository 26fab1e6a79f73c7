"""Files of the scratch-map generator: normal map PNG, height map (PNG16 or EXR), JSON sidecar.

Every file is written atomically (a temporary file in the same folder, then ``os.replace``), so
an interrupted or failed run never leaves a half-written image. The sidecar records every
parameter and the generator version, so ``burnish scratches --from NAME.json`` regenerates the
same pixels; it holds no time stamps or machine paths, so it is itself deterministic.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from burnish import __version__, png
from burnish.errors import UsageError
from burnish.outputs import NewFiles, write_atomic
from burnish.tools.scratches.generator import GENERATOR_VERSION, ScratchMap, ScratchParams

HEIGHT_FORMATS = (".png", ".exr")
NORMAL_ENCODING = ("glTF tangent-space normal map, linear (not sRGB): c = round((n + 1)/2 * (2^bits - 1)); "
                   "+X right, +Y up the image (row 0 is the top)")


def sidecar_path(normal_path: str | os.PathLike) -> Path:
    """The sidecar of ``scratch.png`` is ``scratch.json`` in the same folder."""
    return Path(normal_path).with_suffix(".json")


def check_writable(path: str | os.PathLike, suffixes: tuple[str, ...], what: str) -> Path:
    """Fail early, before any work, if ``path`` has the wrong suffix or cannot be written."""
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise UsageError(f"{what} '{path}' must end in {' or '.join(suffixes)}")
    folder = path.parent
    if not folder.is_dir():
        raise UsageError(f"cannot write '{path}': folder '{folder}' does not exist")
    if path.is_dir():
        raise UsageError(f"cannot write '{path}': it is a folder")
    if not os.access(folder, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise UsageError(f"cannot write '{path}': permission denied")
    return path


def pixels_sha256(pixels: np.ndarray) -> str:
    """SHA-256 of the pixels as big-endian samples, row-major: equal for equal images whatever
    zlib compressed the PNG (the file bytes may differ between zlib builds)."""
    return hashlib.sha256(pixels.astype(pixels.dtype.newbyteorder(">"), copy=False).tobytes()).hexdigest()


def encode_height_png(height: np.ndarray, max_depth: float) -> np.ndarray:
    """Heights in texels (≤ 0) as uint16: c = round((1 + h/max_depth) · 65535); plane = 65535.

    Decode with h = (c/65535 − 1) · max_depth (the sidecar records ``max_depth``).
    """
    if max_depth <= 0.0:
        return np.full(height.shape, 65535, np.uint16)
    scaled = 1.0 + height.astype(np.float64) / max_depth
    return np.rint(np.clip(scaled, 0.0, 1.0) * 65535.0).astype(np.uint16)


def require_openimageio():
    """The OpenImageIO module, or a UsageError saying how to get it (EXR output only)."""
    try:
        import OpenImageIO
    except ImportError:
        raise UsageError("an EXR height map needs OpenImageIO (pip install OpenImageIO); "
                         "or write the height map as .png") from None
    return OpenImageIO


def write_height_exr(path: Path, height: np.ndarray) -> None:
    """Float32 heights in texels, one channel ``Y``, written with OpenImageIO (optional)."""
    require_openimageio()
    from burnish.exr import write_exr

    write_exr(path, height, channel_names=("Y",), attributes={"burnish:heightUnits": "texels"},
              error=UsageError)


def save(scratch: ScratchMap, params: ScratchParams, normal_path: str | os.PathLike, *,
         height_path: str | os.PathLike | None = None, sidecar: bool = True) -> list[Path]:
    """Write the normal map, optionally the height map, and the sidecar; returns the paths.

    Parameters
    ----------
    scratch : from :func:`~burnish.tools.scratches.generator.generate` (with ``height=True`` when
        ``height_path`` is given).
    normal_path : ``.png``; 16- or 8-bit RGB after ``scratch.normal.dtype``.
    height_path : ``.png`` (16-bit gray, see :func:`encode_height_png`) or ``.exr`` (float32).
    """
    normal_path = check_writable(normal_path, (".png",), "the normal map")
    if height_path is not None:
        height_path = check_writable(height_path, HEIGHT_FORMATS, "the height map")
    bits = scratch.normal.dtype.itemsize * 8
    written = []
    try:
        with NewFiles() as created:   # all files or none: a failure removes the ones already written
            png.write_png(created.file(normal_path), scratch.normal)
            written.append(normal_path)
            height_info = None
            if height_path is not None:
                if scratch.height is None:
                    raise ValueError("save(height_path=...) needs generate(..., height=True)")
                if height_path.suffix.lower() == ".exr":
                    write_height_exr(created.file(height_path), scratch.height)
                    height_info = {"format": "exr float32, channel Y", "decode": "h = Y"}
                else:
                    codes = encode_height_png(scratch.height, scratch.max_depth)
                    png.write_png(created.file(height_path), codes)
                    height_info = {"format": "png 16-bit gray", "pixels_sha256": pixels_sha256(codes),
                                   "decode": "h = (c / 65535 - 1) * max_depth"}
                height_info = {"file": _relative(height_path, normal_path.parent), "units": "texels",
                               "max_depth": scratch.max_depth} | height_info
                written.append(height_path)
            if sidecar:
                side = sidecar_path(normal_path)
                record = {
                    "generator": "burnish scratches",
                    "generator_version": GENERATOR_VERSION,
                    "burnish_version": __version__,
                    "params": params.to_json(),
                    "units": {"length": "texels", "height": "texels",
                              "depth": "relative: pit depth d = depth * radius (1 = hemisphere)",
                              "angle": "degrees, counter-clockwise from +x (image right), +Y up the image"},
                    "normal_map": {"file": normal_path.name, "bits": bits, "encoding": NORMAL_ENCODING,
                                   "pixels_sha256": pixels_sha256(scratch.normal)},
                    "height_map": height_info,
                    "regenerate": _regenerate_command(side, normal_path, height_info),
                }
                text = json.dumps(record, indent=2, sort_keys=True) + "\n"
                write_atomic(created.file(side), text.encode())
                written.append(side)
    except OSError as error:
        raise UsageError(f"cannot write '{error.filename or normal_path}': {error.strerror}") from None
    return written


def load_sidecar(path: str | os.PathLike) -> tuple[ScratchParams, dict]:
    """Parameters recorded in a sidecar written by :func:`save`, and the whole record."""
    try:
        record = json.loads(Path(path).read_text())
    except OSError as error:
        raise UsageError(f"cannot read '{path}': {error.strerror}") from None
    except json.JSONDecodeError as error:
        raise UsageError(f"'{path}' is not JSON: {error}") from None
    if not isinstance(record, dict) or "params" not in record:
        raise UsageError(f"'{path}' is not a scratch-map sidecar (no 'params')")
    return ScratchParams.from_json(record["params"]), record


def _regenerate_command(side: Path, normal_path: Path, height_info: dict | None) -> str:
    """The command line, run in the sidecar's folder, that writes these files again."""
    words = ["burnish scratches --from", side.name, "-o", normal_path.name]
    if height_info is not None:
        words += ["--height", height_info["file"]]
    return " ".join(words)


def _relative(path: Path, folder: Path) -> str:
    try:
        return os.path.relpath(path, folder)
    except ValueError:               # another drive on Windows
        return path.name
