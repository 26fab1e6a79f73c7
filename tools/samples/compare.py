"""Is a committed generated file the same as a fresh build of it, on *this* CPU?

Bytes are compared only where the content is integer-exact. Floating-point content is decoded
and compared number by number with a tolerance stated per stored precision, because the last
bits of a float64 computation depend on the machine: numpy dispatches exp/log/pow/trig kernels
per CPU (X86_V2/V3/V4) and OpenBLAS picks its dot-product kernel per CPU (``np.linalg.norm`` of a
glTF quaternion differs by 2 ulps between OpenBLAS's Haswell and SkylakeX kernels, which put a
different last digit into the USD twins' ``xformOp:orient``). A file built on one CPU must be
"current" on every other.

What each kind of file is compared as
-------------------------------------
- ``.png``: decoded pixel codes, exactly. Every PNG under samples/ is made with IEEE basic
  arithmetic and ``sqrt`` only (correctly rounded everywhere; ``test_pixels_are_pinned`` guards
  the scratch generator), so its codes do not depend on the CPU; its bytes depend on zlib.
- ``.exr``: size, channels and stored type exactly; pixels within :data:`ULPS_STORED` units in
  the last place of the stored type (half for the environments).
- ``.gltf`` / ``.json``: the parsed JSON, structure, strings, booleans and integers exactly,
  floats within :data:`RTOL_FLOAT64` (relative) or :data:`ATOL` (absolute); PNG data URIs by
  their decoded pixels.
- ``.bin`` (and a ``.glb``'s BIN chunk): read through the glTF's accessors; FLOAT components
  within :data:`ULPS_STORED` float32 ulps (or :data:`ATOL`), every other byte exactly; embedded
  PNG images by their decoded pixels.
- ``.usdc`` / ``.usda``: both layers exported as USD text and compared token by token: text
  exactly, integers exactly, reals within :data:`ULPS_STORED` ulps of the attribute's type
  (float, half) or :data:`RTOL_FLOAT64` for doubles.
- Anything else (README.md, .txt, an asset that does not parse): bytes.
"""

from __future__ import annotations

import base64
import json
import math
import re
import struct
from pathlib import Path

import numpy as np

#: Relative tolerance for float64 values (JSON numbers, USD doubles). Measured CPU-to-CPU
#: differences are 1–2 ulps (2e-16 relative) for single operations and up to 1e-11 relative
#: after cancellation (the BRDF vectors); the JSON writer rounds to 12 significant digits, so a
#: last-bit change can move the 12th digit (≤ 1e-11 relative). 1e-9 leaves 100× headroom over both.
RTOL_FLOAT64 = 1e-9
#: Absolute floor for values that are zero up to rounding (sin π = 1.2e-16, cancellations):
#: their relative difference is meaningless. Scene units are metres and radiance; 1e-12 is
#: below anything a renderer or a reader could see.
ATOL = 1e-12
#: Tolerance for float32 and half data, in units in the last place of the stored type: a float64
#: value that moved by a few ulps rounds to the same float32/half or to its neighbour (1 ulp);
#: 4 leaves room for values computed in float32 from such inputs.
ULPS_STORED = 4
#: The prefix of a PNG embedded in glTF JSON (the invalid samples carry their maps this way).
PNG_DATA_URI = "data:image/png;base64,"


def difference(current: Path, fresh: Path, *, current_root: Path, fresh_root: Path) -> str | None:
    """None if ``current`` holds the same content as ``fresh`` (see the module docstring), else why not.

    ``current_root``/``fresh_root`` are the folders the two files sit in (to find a ``.bin``'s glTF).
    """
    old, new = current.read_bytes(), fresh.read_bytes()
    if old == new:
        return None
    suffix = fresh.suffix.lower()
    try:
        if suffix == ".png":
            return _png_difference(old, new)
        if suffix == ".exr":
            return _exr_difference(current, fresh)
        if suffix in (".gltf", ".json"):
            return _json_difference(json.loads(old), json.loads(new), "")
        if suffix == ".bin":
            document = _gltf_using(fresh, fresh_root)
            if document is not None:
                return _buffer_difference(document, old, new)
        if suffix == ".glb":
            return _glb_difference(old, new)
        if suffix in (".usdc", ".usda", ".usd"):
            return _usd_difference(current, fresh)
    except (ValueError, KeyError, IndexError, TypeError, struct.error) as error:
        return f"bytes differ and the content does not decode ({error})"
    return "bytes differ"


# ------------------------------------------------------------------------ numbers


def _close64(a: float, b: float) -> bool:
    return abs(a - b) <= max(RTOL_FLOAT64 * max(abs(a), abs(b)), ATOL)


def _ulp_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a − b| in units of the spacing of the stored type at max(|a|, |b|), as float64."""
    a, b = np.asarray(a), np.asarray(b)
    spacing = np.spacing(np.maximum(np.abs(a), np.abs(b))).astype(np.float64)
    with np.errstate(invalid="ignore", over="ignore"):
        return np.abs(a.astype(np.float64) - b.astype(np.float64)) / spacing


def _stored_close(a: np.ndarray, b: np.ndarray) -> tuple[bool, str]:
    """Float arrays of one stored type within ULPS_STORED ulps (or ATOL); NaN only where NaN."""
    a64, b64 = a.astype(np.float64), b.astype(np.float64)
    nan_a, nan_b = np.isnan(a64), np.isnan(b64)
    if not np.array_equal(nan_a, nan_b):
        return False, "NaN in one build only"
    with np.errstate(invalid="ignore"):
        same = (a64 == b64) | nan_a | (np.abs(a64 - b64) <= ATOL) | (_ulp_distance(a, b) <= ULPS_STORED)
    if same.all():
        return True, ""
    worst = int(np.argmax(np.where(same, 0.0, np.abs(a64 - b64))))
    return False, (f"{int((~same).sum())} values differ by more than {ULPS_STORED} ulps, e.g. "
                   f"{a.flat[worst]!r} vs {b.flat[worst]!r}")


# --------------------------------------------------------------------------- kinds


def _png_difference(old: bytes, new: bytes) -> str | None:
    from burnish.png import decode_png

    a, b = decode_png(old), decode_png(new)
    if a.shape != b.shape or a.dtype != b.dtype:
        return f"image is {a.shape} {a.dtype}, the build gives {b.shape} {b.dtype}"
    if not np.array_equal(a, b):
        return f"pixels differ ({int((a != b).any(axis=-1).sum())} pixels)"
    return None


def _exr_difference(current: Path, fresh: Path) -> str | None:
    import OpenImageIO as oiio

    images = []
    for path in (current, fresh):
        source = oiio.ImageInput.open(str(path))
        if source is None:
            raise ValueError(f"{path.name}: not a readable EXR")
        spec = source.spec()
        images.append(((spec.width, spec.height, tuple(spec.channelnames), str(spec.format)),
                       source.read_image("unknown")))
        source.close()
    (old_spec, old), (new_spec, new) = images
    if old_spec != new_spec:
        return f"image is {old_spec}, the build gives {new_spec}"
    ok, why = _stored_close(old, new)
    return None if ok else f"pixels differ: {why}"


def _json_difference(a, b, pointer: str) -> str | None:
    """The JSON pointer of the first difference beyond the tolerance, with both values."""
    stack = [(pointer, a, b)]
    while stack:
        where, x, y = stack.pop()
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (x, y))
        if numbers and (isinstance(x, float) or isinstance(y, float)):
            if not (_close64(float(x), float(y)) or (math.isnan(x) and math.isnan(y))):   # an invalid sample's NaN
                return f"{where or '/'}: {x!r} vs {y!r} (beyond {RTOL_FLOAT64:g} relative)"
        elif type(x) is not type(y):
            return f"{where or '/'}: {type(x).__name__} vs {type(y).__name__}"
        elif isinstance(x, dict):
            if x.keys() != y.keys():
                return f"{where or '/'}: keys differ ({sorted(set(x) ^ set(y))})"
            stack.extend((f"{where}/{key}", x[key], y[key]) for key in reversed(list(x)))
        elif isinstance(x, list):
            if len(x) != len(y):
                return f"{where or '/'}: {len(x)} items vs {len(y)}"
            stack.extend((f"{where}/{i}", u, v) for i, (u, v) in reversed(list(enumerate(zip(x, y)))))
        elif isinstance(x, str) and x != y and x.startswith(PNG_DATA_URI) and y.startswith(PNG_DATA_URI):
            why = _png_difference(base64.b64decode(x[len(PNG_DATA_URI):]), base64.b64decode(y[len(PNG_DATA_URI):]))
            if why:
                return f"{where or '/'}: embedded PNG: {why}"
        elif x != y:
            return f"{where or '/'}: {json.dumps(x)[:60]} vs {json.dumps(y)[:60]}"
    return None


def _gltf_using(bin_path: Path, root: Path) -> dict | None:
    """The glTF beside ``bin_path`` (same stem) if its buffer 0 is that file, else None."""
    gltf = bin_path.with_suffix(".gltf")
    if not gltf.is_file():
        return None
    document = json.loads(gltf.read_bytes())
    buffers = document.get("buffers") or [{}]
    return document if buffers[0].get("uri") == bin_path.name else None


FLOAT = 5126
COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


def _buffer_difference(document: dict, old: bytes, new: bytes) -> str | None:
    """Buffer 0 of ``document``: float32 accessor data within ULPS_STORED, other bytes exact."""
    if len(old) != len(new):
        return f"{len(old)} bytes vs {len(new)}"
    is_float = np.zeros(len(new), bool)
    views = document.get("bufferViews", [])
    for accessor in document.get("accessors", []):
        if accessor.get("componentType") != FLOAT or "bufferView" not in accessor:
            continue
        view = views[accessor["bufferView"]]
        if view.get("buffer", 0) != 0:
            continue
        width = COMPONENTS[accessor["type"]] * 4
        stride = view.get("byteStride", width)
        start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
        element_bytes = start + np.arange(accessor["count"])[:, None] * stride + np.arange(width)[None, :]
        is_float[element_bytes.ravel()] = True
    a, b = np.frombuffer(old, np.uint8), np.frombuffer(new, np.uint8)
    exact = ~is_float
    for index, image in enumerate(document.get("images", [])):
        if "bufferView" in image:     # embedded images: decoded pixels, not bytes
            view = views[image["bufferView"]]
            begin = view.get("byteOffset", 0)
            end = begin + view["byteLength"]
            why = _png_difference(old[begin:end], new[begin:end]) if image.get("mimeType") == "image/png" else \
                (None if old[begin:end] == new[begin:end] else "bytes differ")
            if why:
                return f"/images/{index}: {why}"
            exact[begin:end] = False
    if not np.array_equal(a[exact], b[exact]):
        first = int(np.flatnonzero(exact & (a != b))[0])
        return f"byte {first} (not float data) differs"
    words = np.flatnonzero(is_float[::4])   # float32 data is 4-byte aligned (glTF 2.0 §3.6.2.4)
    if len(words):
        ok, why = _stored_close(_float32_words(old)[words], _float32_words(new)[words])
        if not ok:
            return f"float32 data: {why}"
    return None


def _float32_words(data: bytes) -> np.ndarray:
    return np.frombuffer(data, "<f4", len(data) // 4)


def _glb_difference(old: bytes, new: bytes) -> str | None:
    from burnish.tools.validate.reading import parse_glb

    a, b = parse_glb(old), parse_glb(new)
    why = _json_difference(json.loads(a.json_bytes), json.loads(b.json_bytes), "")
    if why:
        return f"JSON chunk: {why}"
    if (a.bin_offset is None) != (b.bin_offset is None):
        return "a BIN chunk in one build only"
    if a.bin_offset is None:
        return None
    document = json.loads(b.json_bytes)
    why = _buffer_difference(document, old[a.bin_offset:a.bin_offset + a.bin_length],
                             new[b.bin_offset:b.bin_offset + b.bin_length])
    return f"BIN chunk: {why}" if why else None


# ------------------------------------------------------------------------------ USD

#: One real or integer literal in USD text (not inside an identifier such as ``float3``).
_NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w.])|(?<![\w.])[-+]?(?:inf|nan)\b")
#: The value type of an attribute line: ``point3f[] points = [...]``, ``uniform token x = ...``.
_ATTRIBUTE_TYPE = re.compile(r"^\s*(?:(?:custom|uniform|prepend|append)\s+)*([A-Za-z]\w*)(?:\[\])?\s+[\w:.]+\s*=")
_FLOAT32_TYPES = re.compile(r"^(float\d?|point3f|normal3f|vector3f|color[34]f|texCoord[23]f|quatf|matrix\df?f)$")
_HALF_TYPES = re.compile(r"^(half\d?|point3h|normal3h|vector3h|color[34]h|texCoord[23]h|quath)$")


def _usd_text(path: Path) -> str:
    from pxr import Sdf

    layer = Sdf.Layer.OpenAsAnonymous(str(path))
    if layer is None:
        raise ValueError(f"{path.name}: not a readable USD layer")
    return layer.ExportToString()


def _usd_difference(current: Path, fresh: Path) -> str | None:
    old, new = _usd_text(current).splitlines(), _usd_text(fresh).splitlines()
    if len(old) != len(new):
        return f"{len(old)} lines of USD text vs {len(new)}"
    for number, (a, b) in enumerate(zip(old, new), 1):
        if a == b:
            continue
        if _NUMBER.split(a) != _NUMBER.split(b):
            return f"USD text line {number} differs: {a.strip()[:80]!r} vs {b.strip()[:80]!r}"
        kind = _ATTRIBUTE_TYPE.match(b)
        dtype = np.float64
        if kind and _FLOAT32_TYPES.match(kind.group(1)):
            dtype = np.float32
        elif kind and _HALF_TYPES.match(kind.group(1)):
            dtype = np.float16
        for x, y in zip(_NUMBER.findall(a), _NUMBER.findall(b)):
            if x == y:
                continue
            if not any(c in x + y for c in ".eEn"):       # integers: exact
                return f"USD text line {number}: integer {x} vs {y}"
            if dtype is np.float64:
                if not _close64(float(x), float(y)):
                    return f"USD text line {number}: {x} vs {y} (beyond {RTOL_FLOAT64:g} relative)"
            else:
                ok, why = _stored_close(np.array([float(x)], dtype), np.array([float(y)], dtype))
                if not ok:
                    return f"USD text line {number}: {why}"
    return None
