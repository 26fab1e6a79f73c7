"""Material objects for the samples: the extension plus the core fallback the spec prescribes.

Every material with ``EXT_materials_scratched_anisotropy`` also carries a core
``pbrMetallicRoughness`` that renderers unaware of the extension use (spec eq. (40)):
metallicFactor 1 for metals and

- Ashikhmin–Shirley: α_i = √(2/(e_i + 2)) (Walter et al. 2007, Phong ↔ Beckmann),
- Ward: α_i as given,
- roughnessFactor = (α_x α_y)^{1/4};  GGX: the core roughness itself (it is GGX's input).

Only the properties a sample sets are written (defaults stay implicit where a sample means to
test them), and never a property the chosen distribution ignores (validate warns about those).
"""

from __future__ import annotations

import math

EXTENSION = "EXT_materials_scratched_anisotropy"
KHR_TEXTURE_TRANSFORM = "KHR_texture_transform"
KHR_MATERIALS_ANISOTROPY = "KHR_materials_anisotropy"

# Base colours (linear): polished aluminium-like silver for the paper's metals, white for the
# furnace (F0 = 1 makes Schlick's F exactly 1, so only D and V decide the energy).
SILVER = (0.91, 0.92, 0.92, 1.0)
STEEL = (0.78, 0.76, 0.73, 1.0)
WHITE = (1.0, 1.0, 1.0, 1.0)
DEFAULT_EXPONENTS = (100.0, 100.0)
DEFAULT_WARD = (0.2, 0.2)


def alpha_from_exponent(e: float) -> float:
    """Beckmann α of an Ashikhmin–Shirley (Phong) exponent: √(2/(e + 2)) (spec eq. (40))."""
    return math.sqrt(2.0 / (e + 2.0))


def exponent_from_alpha(alpha: float) -> float:
    """The inverse of :func:`alpha_from_exponent`: e = 2/α² − 2."""
    return 2.0 / (alpha * alpha) - 2.0


def fallback_roughness(extension: dict, core_roughness: float | None = None) -> float:
    """roughnessFactor of the core fallback for an extension object (spec eq. (40))."""
    from burnish.conformance.model.brdf import fallback_roughness as eq29

    return eq29(extension.get("distribution", "ashikhmin-shirley"), extension.get("exponents", DEFAULT_EXPONENTS),
                extension.get("wardRoughness", DEFAULT_WARD), core_roughness)


def texture_info(index: int, *, scale: float | None = None, tex_coord: int | None = None,
                 transform: dict | None = None) -> dict:
    """A (normal)textureInfo; ``transform`` is a KHR_texture_transform object."""
    info: dict = {"index": index}
    if tex_coord is not None:
        info["texCoord"] = tex_coord
    if scale is not None:
        info["scale"] = scale
    if transform is not None:
        info["extensions"] = {KHR_TEXTURE_TRANSFORM: transform}
    return info


def scratched(name: str, extension: dict, *, base_color=SILVER, metallic: float = 1.0,
              roughness: float | None = None, normal_texture: dict | None = None,
              anisotropy: dict | None = None, double_sided: bool = False) -> dict:
    """A material with the extension and its fallback.

    Parameters
    ----------
    extension : the EXT_materials_scratched_anisotropy object as it is to be written.
    roughness : the core roughness, required for ggx (α = roughness², eq. (9)); for the
        other distributions it is always the fallback of eq. (40) and must be left out.
    normal_texture : a core normalTexture (with deformation "none" the whole tangent frame
        tilts with it and the MDF does not deform).
    anisotropy : a KHR_materials_anisotropy object (GGX's strength and rotation; ignored by
        AS and Ward, where it is only a fallback for renderers without our extension).
    """
    if extension.get("distribution") != "ggx":
        if roughness is not None:
            raise ValueError(f"{name}: the fallback roughness of a non-ggx material is eq. (40)'s")
    roughness = fallback_roughness(extension, roughness)
    material = {
        "name": name,
        "pbrMetallicRoughness": {"baseColorFactor": list(base_color), "metallicFactor": metallic,
                                 "roughnessFactor": roughness},
        "extensions": {EXTENSION: extension},
    }
    if anisotropy is not None:
        material["extensions"][KHR_MATERIALS_ANISOTROPY] = anisotropy
    if normal_texture is not None:
        material["normalTexture"] = normal_texture
    if double_sided:
        material["doubleSided"] = True
    return material


def core(name: str, *, base_color=SILVER, metallic: float = 1.0, roughness: float = 0.3,
         anisotropy: dict | None = None, normal_texture: dict | None = None) -> dict:
    """A core metallic-roughness material (optionally with KHR_materials_anisotropy)."""
    material = {"name": name,
                "pbrMetallicRoughness": {"baseColorFactor": list(base_color), "metallicFactor": metallic,
                                         "roughnessFactor": roughness}}
    if anisotropy is not None:
        material["extensions"] = {KHR_MATERIALS_ANISOTROPY: anisotropy}
    if normal_texture is not None:
        material["normalTexture"] = normal_texture
    return material


def ashikhmin_shirley(ex: float, ey: float, **properties) -> dict:
    """An extension object for AS (``distribution`` left implicit: it is the default)."""
    return {"exponents": [ex, ey], **properties}


def ward(ax: float, ay: float, **properties) -> dict:
    return {"distribution": "ward", "wardRoughness": [ax, ay], **properties}


def ggx(**properties) -> dict:
    return {"distribution": "ggx", **properties}


def scratch(index: int, *, scale: float | None = None, transform: dict | None = None,
            tex_coord: int | None = None) -> dict:
    """The ``scratchTexture`` property (a normalTextureInfo)."""
    return {"scratchTexture": texture_info(index, scale=scale, tex_coord=tex_coord, transform=transform)}
