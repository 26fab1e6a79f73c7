"""Validator rules for the mistakes authors make that are valid JSON and wrong assets.

``burnish.tools.validate.rules.validate_json`` hands its diagnostics here (:func:`refine`), which
adds or sharpens:

* **near-miss extension names** (error): an extension key or an ``extensionsUsed`` /
  ``extensionsRequired`` entry within a few edits of ``EXT_materials_scratched_anisotropy``,
  ``KHR_materials_anisotropy`` or ``KHR_texture_transform`` ("did you mean …?");
* **"did you mean"** on unknown properties of the extension object and its scratchTexture; an
  unknown name that is a near miss of a known one (``exponent``) becomes an error, since the
  value the author meant is silently replaced by the default;
* **KHR_materials_anisotropy and KHR_texture_transform** objects that the extension reads
  (on a material, its scratchTexture, its anisotropyTexture) checked by the renderer's own
  readers (:func:`burnish.scene.materials.read_anisotropy`, :func:`~burnish.scene.materials.texture_ref`):
  what ``burnish render`` refuses is an error here, with the same message;
* a **warning** when a material has KHR_materials_anisotropy and the extension with a
  distribution other than ``ggx`` (the default is ashikhmin-shirley, which ignores it);
* a **warning** when a scratch map does not decode to unit-length normals with z > 0 (a colour
  photo or an sRGB bump map used by mistake): :func:`scratch_map_warnings`, which
  ``validate_bytes`` calls (the loader, which validates with ``validate_json`` and decodes the
  images itself, does not pay for decoding them twice).
"""

from __future__ import annotations

import difflib
from pathlib import Path

import numpy as np

from burnish.tools.validate.report import (Diagnostic, ERROR, EXTENSION, KHR_MATERIALS_ANISOTROPY,
                                           KHR_TEXTURE_TRANSFORM, WARNING)
from burnish.tools.validate.schema import DEFAULT_DISTRIBUTION
from burnish.tools.validate.values import pointer_join

KNOWN_EXTENSIONS = (EXTENSION, KHR_MATERIALS_ANISOTROPY, KHR_TEXTURE_TRANSFORM)
# difflib ratio above which a name counts as a misspelling of a known one: 0.9 catches one or two
# edits in these 20- to 34-character names (EXT_material_scratched_anisotropy: 0.99) and leaves
# other Khronos names alone (KHR_materials_specular vs KHR_materials_anisotropy: 0.78).
NEAR_MISS_EXTENSION = 0.9
# For property names (5 to 16 characters): exponent vs exponents 0.94, rotaton vs rotation 0.93.
NEAR_MISS_PROPERTY = 0.8
# A scratch map "decodes to normals" when the median | |n| − 1 | is below the first bound and at
# most the second fraction of its texels is invalid (|n|² < 0.25 or n.z ≤ 0, spec eq. (17)).
# Measured: authored maps (samples/textures, tools/images) have a median error ≤ 2e-5 (8-bit
# rounding) and no invalid texels; samples/textures/invalid-texels.png, invalid on purpose in half
# its cells, has 50 % invalid texels and a median error of 1e-5; a colour photo or a grey height
# map has a median error of 0.2–0.6 (tools/tests/test_validate_traps.py measures two).
MAX_INVALID_FRACTION = 0.75
MAX_MEDIAN_LENGTH_ERROR = 0.1
UNKNOWN_PREFIX = 'unknown property "'


def refine(document, *, file: str, kind: str, diagnostics: list[Diagnostic], glb_bin_from_file: bool = False
           ) -> list[Diagnostic]:
    """``diagnostics`` with the traps' findings: unknown-property messages sharpened, new ones appended."""
    diagnostics = [_did_you_mean(d, document) for d in diagnostics]
    if kind in ("gltf", "glb") and isinstance(document, dict):
        diagnostics += _near_miss_extensions(document, file)
        diagnostics += _renderer_rules(document, file, glb=kind == "glb")
        diagnostics += _anisotropy_distribution(document, file)
    return list(dict.fromkeys(diagnostics))


def scratch_map_warnings(document, *, file: str, kind: str, diagnostics: list[Diagnostic],
                         glb_bin: bytes | None = None) -> list[Diagnostic]:
    """Warnings for scratch maps that are no normal maps; nothing when the asset has errors already
    (an image that cannot be found or decoded is the loader's to report)."""
    if kind not in ("gltf", "glb") or not isinstance(document, dict) or \
            any(d.severity == ERROR for d in diagnostics):
        return []
    return _scratch_maps_decode(document, file, glb_bin=glb_bin, glb=kind == "glb")


# ----------------------------------------------------------------- names


def _close(name: str, known, cutoff: float) -> str | None:
    matches = difflib.get_close_matches(name, list(known), n=1, cutoff=cutoff)
    return matches[0] if matches and matches[0] != name else None


def _did_you_mean(diagnostic: Diagnostic, document) -> Diagnostic:
    """'unknown property "exponent"' gets "did you mean "exponents"?"; an error when "exponents" is absent.

    Absent, the value the author meant is silently replaced by the default; present (both
    spelled), the stray name is only noise and stays a warning, as any unknown property.
    """
    message = diagnostic.message
    if not message.startswith(UNKNOWN_PREFIX) or "(allowed: " not in message:
        return diagnostic
    name = message[len(UNKNOWN_PREFIX):].split('"', 1)[0]
    known = message.rsplit("(allowed: ", 1)[1].rstrip(")").split(", ")
    guess = _close(name, known, NEAR_MISS_PROPERTY)
    if guess is None:
        return diagnostic
    parent = _resolve(document, diagnostic.pointer.rsplit("/", 1)[0])
    allowed = f'(allowed: {", ".join(known)})'
    if isinstance(parent, dict) and guess in parent:
        return Diagnostic(WARNING, diagnostic.file, diagnostic.pointer,
                          f'unknown property "{name}" is ignored: did you mean "{guess}", which is also set? '
                          f"{allowed}")
    return Diagnostic(ERROR, diagnostic.file, diagnostic.pointer,
                      f'unknown property "{name}": did you mean "{guess}"? As written it is ignored and '
                      f'"{guess}" takes its default {allowed}')


def _resolve(document, pointer: str):
    """The value at an RFC 6901 pointer, or None."""
    value = document
    for token in pointer.split("/")[1:] if pointer else []:
        token = token.replace("~1", "/").replace("~0", "~")
        if isinstance(value, dict) and token in value:
            value = value[token]
        elif isinstance(value, list) and token.isdigit() and int(token) < len(value):
            value = value[int(token)]
        else:
            return None
    return value


def _near_miss_extensions(document: dict, file: str) -> list[Diagnostic]:
    found = []

    def check(name, pointer):
        if isinstance(name, str) and name not in KNOWN_EXTENSIONS:
            guess = _close(name, KNOWN_EXTENSIONS, NEAR_MISS_EXTENSION)
            if guess:
                found.append(Diagnostic(ERROR, file, pointer, f'extension "{name}" is unknown: did you mean '
                                                              f'"{guess}"? Renderers ignore it as written'))

    for key in ("extensionsUsed", "extensionsRequired"):
        values = document.get(key)
        for position, name in enumerate(values if isinstance(values, list) else []):
            check(name, f"/{key}/{position}")
    stack = [("", document)]
    while stack:
        pointer, value = stack.pop()
        if isinstance(value, dict):
            for key, item in value.items():
                if key == "extensions" and isinstance(item, dict):
                    for name in item:
                        check(name, pointer_join(pointer, key, name))
                stack.append((pointer_join(pointer, key), item))
        elif isinstance(value, list):
            stack += [(pointer_join(pointer, i), item) for i, item in enumerate(value)]
    return sorted(found, key=lambda d: d.pointer)


# ----------------------------------------------------------------- the renderer's rules


class _Refused(Exception):
    def __init__(self, pointer: str, message: str):
        super().__init__(message)
        self.pointer, self.message = pointer, message


def _checking_document(document: dict, file: str):
    """A loader Document whose failures carry their pointer (instead of a formatted SceneError)."""
    from burnish.scene.document import Document

    class Checking(Document):
        def fail(self, pointer, message):
            raise _Refused(pointer, message)

    return Checking(document, file=file, folder=Path(file).parent)


class _IndexOnlyTextures:
    """The loader's Textures without image decoding: the texture and its source must exist."""

    def __init__(self, doc):
        self.doc = doc

    def texture(self, index: int, pointer: str):
        from burnish.scene.model import Texture

        texture = self.doc.element("textures", index, pointer, "texture")
        if "source" in texture:
            self.doc.index(texture, "source", f"/textures/{index}", "images", "image")
        return Texture(image=np.zeros((1, 1, 4), np.uint8))


def _renderer_rules(document: dict, file: str, *, glb: bool) -> list[Diagnostic]:
    """KHR_materials_anisotropy (and its texture's KHR_texture_transform) and the scratch map's
    KHR_texture_transform, read by the loader's own functions."""
    from burnish.scene.materials import read_anisotropy, texture_ref

    materials = document.get("materials")
    if not isinstance(materials, list):
        return []
    doc = _checking_document(document, file)
    textures = _IndexOnlyTextures(doc)
    found = []
    for index, material in enumerate(materials):
        if not isinstance(material, dict):
            continue
        where = f"/materials/{index}"
        extensions = material.get("extensions")
        if not isinstance(extensions, dict):
            continue
        checks = []
        if KHR_MATERIALS_ANISOTROPY in extensions:
            checks.append(lambda: read_anisotropy(doc, textures, material, where))
        scratched = extensions.get(EXTENSION)
        if isinstance(scratched, dict) and isinstance(scratched.get("scratchTexture"), dict):
            at = pointer_join(where, "extensions", EXTENSION)
            # Only the transform: the scratchTexture itself is the schema's and validate.py's.
            transform = (scratched["scratchTexture"].get("extensions") or {})
            if isinstance(transform, dict) and KHR_TEXTURE_TRANSFORM in transform:
                checks.append(lambda: texture_ref(doc, textures, scratched, "scratchTexture", at))
        for check in checks:
            try:
                check()
            except _Refused as refused:
                found.append(Diagnostic(ERROR, file, refused.pointer, refused.message))
    return found


def _anisotropy_distribution(document: dict, file: str) -> list[Diagnostic]:
    found = []
    materials = document.get("materials")
    for index, material in enumerate(materials if isinstance(materials, list) else []):
        extensions = material.get("extensions") if isinstance(material, dict) else None
        if not isinstance(extensions, dict) or KHR_MATERIALS_ANISOTROPY not in extensions:
            continue
        scratched = extensions.get(EXTENSION)
        if not isinstance(scratched, dict):
            continue
        distribution = scratched.get("distribution", DEFAULT_DISTRIBUTION)
        if distribution != "ggx":
            said = f'is "{distribution}"' if "distribution" in scratched else f'defaults to "{DEFAULT_DISTRIBUTION}"'
            found.append(Diagnostic(
                WARNING, file, pointer_join(f"/materials/{index}/extensions", EXTENSION, "distribution"),
                f"the material has {KHR_MATERIALS_ANISOTROPY}, but distribution {said}, which ignores it: "
                f'the scratches deform a different lobe (allowed: "distribution": "ggx" to scratch the '
                f"{KHR_MATERIALS_ANISOTROPY} lobe)"))
    return found


# ----------------------------------------------------------------- scratch-map contents


def _scratch_maps_decode(document: dict, file: str, *, glb_bin: bytes | None, glb: bool) -> list[Diagnostic]:
    """Decode each scratch map once; warn when it does not look like a tangent-space normal map."""
    from burnish.scene.accessors import Buffers
    from burnish.scene.errors import SceneError
    from burnish.scene.materials import Textures

    users: dict[int, str] = {}
    for index, material in enumerate(document.get("materials") or []):
        info = ((material.get("extensions") or {}).get(EXTENSION) or {}).get("scratchTexture")
        if isinstance(info, dict) and isinstance(info.get("index"), int):
            users.setdefault(info["index"], f"/materials/{index}/extensions/{EXTENSION}/scratchTexture/index")
    if not users:
        return []
    if glb and glb_bin is None:
        return []
    from burnish.scene.document import Document

    doc = Document(document, file=file, folder=Path(file).parent, glb_bin=glb_bin)
    textures = Textures(doc, Buffers(doc))
    found = []
    for texture, pointer in users.items():
        try:
            decoded = textures.texture(texture, pointer)
        except SceneError:
            continue            # an unreadable image: the loader's message says why when rendering
        if decoded is None:
            continue
        invalid, length_error = normal_map_statistics(decoded.image)
        if invalid > MAX_INVALID_FRACTION or length_error > MAX_MEDIAN_LENGTH_ERROR:
            found.append(Diagnostic(
                WARNING, file, pointer,
                f"the scratch map {decoded.name} does not look like a tangent-space normal map: "
                f"{invalid:.0%} of its texels decode to |n| < 0.5 or z <= 0 (Δ = 0 there) and the median "
                f"| |n| - 1 | is {length_error:.2f} (allowed: linear RGB normals, (2c - 1) of unit length "
                f"with z > 0, e.g. from burnish scratches; not a photo or an sRGB height map)"))
    return found


def normal_map_statistics(image: np.ndarray) -> tuple[float, float]:
    """(fraction of invalid texels by spec eq. (17), median | |n| − 1 |) of an (H, W, C) image."""
    if image.ndim != 3 or image.shape[2] < 3:
        return 1.0, 1.0
    top = 65535.0 if image.dtype == np.uint16 else 255.0
    n = 2.0 * image[..., :3].astype(np.float64) / top - 1.0       # spec eq. (16)
    squared = np.einsum("...i,...i->...", n, n)
    invalid = (squared < 0.25) | (n[..., 2] <= 0.0)
    return float(invalid.mean()), float(np.median(np.abs(np.sqrt(squared) - 1.0)))
