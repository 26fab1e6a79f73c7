"""glTF materials into :class:`~burnish.scene.model.Material`, textures and images decoded.

The core metallic-roughness material (glTF 2.0 §3.9) with its normal, occlusion and emissive
textures; KHR_texture_transform on every texture slot (its ``texCoord`` overrides the slot's);
KHR_materials_anisotropy; KHR_materials_emissive_strength (folded into ``emissive``); and
EXT_materials_scratched_anisotropy with the spec's defaults (CONTRACT.md property table). The
extension object has already passed the schema and the spec's rules in
``burnish.tools.validate`` when this module reads it.

Every material of the document is read and every image it uses is decoded once, even if no
node draws the material, so that a broken texture fails the same way whichever scene is shown.
"""

from __future__ import annotations

import numpy as np

from burnish.tools.validate.report import EXTENSION
from burnish.tools.validate.values import pointer_join

from . import limits
from .accessors import Buffers
from .document import Document
from .images import ImageError, decode_bytes, decode_file
from .model import (CLAMP_TO_EDGE, MIRRORED_REPEAT, REPEAT, Anisotropy, Material, ScratchedAnisotropy,
                    Texture, TextureRef, TextureTransform)
from .uris import UriError, decode_data_uri, is_data_uri, resolve_path

KHR_TEXTURE_TRANSFORM = "KHR_texture_transform"
KHR_MATERIALS_ANISOTROPY = "KHR_materials_anisotropy"
KHR_MATERIALS_EMISSIVE_STRENGTH = "KHR_materials_emissive_strength"

MAG_FILTERS = {9728: "NEAREST", 9729: "LINEAR"}
MIN_FILTERS = {9728: "NEAREST", 9729: "LINEAR", 9984: "NEAREST_MIPMAP_NEAREST", 9985: "LINEAR_MIPMAP_NEAREST",
               9986: "NEAREST_MIPMAP_LINEAR", 9987: "LINEAR_MIPMAP_LINEAR"}
WRAP_MODES = {CLAMP_TO_EDGE: "CLAMP_TO_EDGE", MIRRORED_REPEAT: "MIRRORED_REPEAT", REPEAT: "REPEAT"}
ALPHA_MODES = ("OPAQUE", "MASK", "BLEND")
DISTRIBUTIONS = ("ashikhmin-shirley", "ward", "ggx")
DEFORMATIONS = ("none", "linear", "smooth")
# A tangent-space normal map needs x, y and z: RGB or RGBA (glTF 2.0 §3.9.3 normalTexture).
NORMAL_MAP_CHANNELS = 3


def load_materials(doc: Document, buffers: Buffers) -> list[Material]:
    """Every ``materials[i]`` in order, so that a primitive's ``material`` index stays valid."""
    textures = Textures(doc, buffers)
    return [_material(doc, textures, index) for index in range(len(doc.array("materials")))]


class Textures:
    """``textures[i]`` as :class:`Texture` (decoded once; images shared between textures)."""

    def __init__(self, doc: Document, buffers: Buffers):
        self.doc, self.buffers = doc, buffers
        self._textures: dict[int, Texture | None] = {}
        self._images: dict[int, tuple[np.ndarray, str]] = {}

    def texture(self, index: int, pointer: str) -> Texture | None:
        """Texture ``index`` (read at ``pointer``); None, with a warning, when it has no ``source``."""
        doc = self.doc
        texture = doc.element("textures", index, pointer, "texture")
        if index in self._textures:
            return self._textures[index]
        where = f"/textures/{index}"
        if "source" not in texture:
            names = ", ".join(sorted(doc.obj(texture, "extensions", where) or {})) or "none"
            doc.warn(where, f"texture {index} has no core source (extensions: {names}); the texture slots "
                            "that use it are ignored (allowed: a PNG or JPEG image in source)")
            self._textures[index] = None
            return None
        source = doc.index(texture, "source", where, "images", "image")
        image, name = self.image(source)
        result = Texture(image=image, name=name)
        if "sampler" in texture:
            sampler_index = doc.index(texture, "sampler", where, "samplers", "sampler")
            sampler = doc.array("samplers")[sampler_index]
            at = f"/samplers/{sampler_index}"
            result.wrap_s = doc.enum(sampler, "wrapS", at, WRAP_MODES, REPEAT)
            result.wrap_t = doc.enum(sampler, "wrapT", at, WRAP_MODES, REPEAT)
            result.mag_filter = doc.enum(sampler, "magFilter", at, MAG_FILTERS, None)
            result.min_filter = doc.enum(sampler, "minFilter", at, MIN_FILTERS, None)
        self._textures[index] = result
        return result

    def image(self, index: int) -> tuple[np.ndarray, str]:
        """Decoded ``images[index]`` and its name for messages (the URI, or where it is embedded)."""
        if index in self._images:
            return self._images[index]
        doc, where = self.doc, f"/images/{index}"
        image = doc.array("images")[index]
        if ("uri" in image) == ("bufferView" in image):
            doc.fail(where, 'an image has exactly one of "uri" and "bufferView" '
                            f'(this one has {"both" if "uri" in image else "neither"})')
        try:
            if "uri" in image:
                uri = doc.string(image, "uri", where)
                if is_data_uri(uri):
                    pixels, name = decode_bytes(_data_uri(doc, uri, where), doc.budget), f"{where} (data URI)"
                else:
                    path = _resolve(doc, uri, where)
                    pixels, name = decode_file(path, doc.budget), uri
            else:
                view = doc.integer(image, "bufferView", where, minimum=0)
                data, _ = self.buffers.buffer_view(view, pointer_join(where, "bufferView"))
                pixels, name = decode_bytes(bytes(data), doc.budget), f"bufferView {view}"
        except ImageError as error:
            doc.fail(where, f"image {index} {error}")
        self._images[index] = pixels, name
        return pixels, name


def _data_uri(doc: Document, uri: str, where: str) -> bytes:
    try:
        return decode_data_uri(uri)[0]
    except UriError as error:
        doc.fail(pointer_join(where, "uri"), str(error))


def _resolve(doc: Document, uri: str, where: str):
    try:
        return resolve_path(uri, doc.folder)
    except UriError as error:
        doc.fail(pointer_join(where, "uri"), str(error))


def texture_ref(doc: Document, textures: Textures, parent: dict, key: str, pointer: str, *,
                scale_key: str | None = None, scale_range: tuple[float, float] | None = None,
                normal_map: bool = False) -> TextureRef | None:
    """The textureInfo ``parent[key]``: texture, texCoord (after KHR_texture_transform), scale.

    ``scale_key`` names normalTextureInfo ``scale`` or occlusion ``strength``; ``normal_map``
    asks for at least RGB.
    """
    info = doc.obj(parent, key, pointer)
    if info is None:
        return None
    where = pointer_join(pointer, key)
    texture = textures.texture(doc.integer(info, "index", where, minimum=0), pointer_join(where, "index"))
    if texture is None:
        return None
    if normal_map and texture.image.shape[2] < NORMAL_MAP_CHANNELS:
        doc.fail(where, f"{key} is a tangent-space normal map but its image {texture.name} has "
                        f"{texture.image.shape[2]} channel(s) (allowed: RGB or RGBA)")
    low, high = scale_range or (None, None)
    ref = TextureRef(texture=texture, texcoord=doc.integer(info, "texCoord", where, 0, minimum=0),
                     scale=doc.number(info, scale_key, where, 1.0, minimum=low, maximum=high)
                     if scale_key else 1.0)
    transform = doc.extension(info, KHR_TEXTURE_TRANSFORM, where)
    if transform is not None:
        at = pointer_join(where, "extensions", KHR_TEXTURE_TRANSFORM)
        ref.transform = TextureTransform(offset=doc.numbers(transform, "offset", at, 2, (0.0, 0.0)),
                                         rotation=limits.reduce_angle(doc.number(transform, "rotation", at, 0.0)),
                                         scale=doc.numbers(transform, "scale", at, 2, (1.0, 1.0)))
        ref.texcoord = doc.integer(transform, "texCoord", at, ref.texcoord, minimum=0)
    return ref


def _material(doc: Document, textures: Textures, index: int) -> Material:
    where = f"/materials/{index}"
    material = doc.element("materials", index, where, "material")
    name = material.get("name")
    result = Material(name=name if isinstance(name, str) else "")
    pbr = doc.obj(material, "pbrMetallicRoughness", where)
    if pbr is not None:
        at = pointer_join(where, "pbrMetallicRoughness")
        result.base_color = doc.numbers(pbr, "baseColorFactor", at, 4, result.base_color, minimum=0, maximum=1)
        result.base_color_texture = texture_ref(doc, textures, pbr, "baseColorTexture", at)
        result.metallic = doc.number(pbr, "metallicFactor", at, result.metallic, minimum=0, maximum=1)
        result.roughness = doc.number(pbr, "roughnessFactor", at, result.roughness, minimum=0, maximum=1)
        result.metallic_roughness_texture = texture_ref(doc, textures, pbr, "metallicRoughnessTexture", at)
    result.normal_texture = texture_ref(doc, textures, material, "normalTexture", where,
                                        scale_key="scale", normal_map=True)
    result.occlusion_texture = texture_ref(doc, textures, material, "occlusionTexture", where,
                                           scale_key="strength", scale_range=(0.0, 1.0))
    result.emissive = doc.numbers(material, "emissiveFactor", where, 3, result.emissive, minimum=0, maximum=1)
    result.emissive_texture = texture_ref(doc, textures, material, "emissiveTexture", where)
    result.alpha_mode = doc.string(material, "alphaMode", where, result.alpha_mode, allowed=ALPHA_MODES)
    result.alpha_cutoff = doc.number(material, "alphaCutoff", where, result.alpha_cutoff, minimum=0)
    result.double_sided = doc.boolean(material, "doubleSided", where, result.double_sided)

    strength = doc.extension(material, KHR_MATERIALS_EMISSIVE_STRENGTH, where)
    if strength is not None:
        at = pointer_join(where, "extensions", KHR_MATERIALS_EMISSIVE_STRENGTH)
        factor = doc.number(strength, "emissiveStrength", at, 1.0, minimum=0, maximum=limits.MAX_INTENSITY)
        result.emissive = tuple(factor * channel for channel in result.emissive)

    result.anisotropy = read_anisotropy(doc, textures, material, where)

    scratched = doc.extension(material, EXTENSION, where)
    if scratched is not None:
        result.scratched = _scratched(doc, textures, scratched, pointer_join(where, "extensions", EXTENSION))
    return result


def read_anisotropy(doc: Document, textures: Textures, material: dict, where: str) -> Anisotropy | None:
    """KHR_materials_anisotropy of the material at ``where``; None when absent.

    ``burnish validate`` runs this too (burnish.tools.validate.traps), so that what the
    renderer refuses is an error there as well.
    """
    anisotropy = doc.extension(material, KHR_MATERIALS_ANISOTROPY, where)
    if anisotropy is None:
        return None
    at = pointer_join(where, "extensions", KHR_MATERIALS_ANISOTROPY)
    return Anisotropy(strength=doc.number(anisotropy, "anisotropyStrength", at, 0.0, minimum=0, maximum=1),
                      rotation=limits.reduce_angle(doc.number(anisotropy, "anisotropyRotation", at, 0.0)),
                      texture=texture_ref(doc, textures, anisotropy, "anisotropyTexture", at))


def _scratched(doc: Document, textures: Textures, extension: dict, at: str) -> ScratchedAnisotropy:
    """EXT_materials_scratched_anisotropy; absent properties take the spec's defaults.

    The ranges are the schema's, already checked by ``burnish.tools.validate``; only the types
    are read here.
    """
    defaults = ScratchedAnisotropy()
    return ScratchedAnisotropy(
        distribution=doc.string(extension, "distribution", at, defaults.distribution, allowed=DISTRIBUTIONS),
        exponents=doc.numbers(extension, "exponents", at, 2, defaults.exponents),
        ward_roughness=doc.numbers(extension, "wardRoughness", at, 2, defaults.ward_roughness),
        rotation=limits.reduce_angle(doc.number(extension, "rotation", at, defaults.rotation)),
        deformation=doc.string(extension, "deformation", at, defaults.deformation, allowed=DEFORMATIONS),
        energy_conserving=doc.boolean(extension, "energyConserving", at, defaults.energy_conserving),
        scratch=texture_ref(doc, textures, extension, "scratchTexture", at, scale_key="scale", normal_map=True),
    )
