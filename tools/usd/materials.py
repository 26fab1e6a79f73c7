"""glTF materials ⇄ USD shading networks (the extension's Sdr node plus a UsdPreviewSurface fallback).

One material becomes (paths relative to the Material prim):

=========================  =======================================================================
``ScratchedAnisotropy``    the ``EXT_materials_scratched_anisotropy`` node, on the render context
                           ``scratchedAnisotropy`` (only when the material uses the extension)
``PreviewSurface``         UsdPreviewSurface on the universal ``outputs:surface``: the glTF base
                           colour, metallic, normal, occlusion, emissive and opacity; roughness
                           from spec eq. (40) for ashikhmin-shirley and ward
``<Slot>Texture``          one UsdUVTexture per glTF texture slot (``BaseColorTexture``,
                           ``MetallicRoughnessTexture``, ``NormalTexture``, ``OcclusionTexture``,
                           ``EmissiveTexture``, ``ScratchTexture``), with the glTF factor folded
                           into ``inputs:scale`` (normal maps and the scratch map: scale/bias decode
                           [0, 1] to [−1, 1])
``<Slot>Transform``        UsdTransform2d for a slot's KHR_texture_transform
``TexCoord<n>``            UsdPrimvarReader_float2 reading ``st`` (n = 0) or ``st<n>`` (TEXCOORD_n)
=========================  =======================================================================

Node inputs are authored only for the glTF properties present in the JSON (the node's defaults
are the extension's and glTF's), so :func:`burnish.tools.usd.material_reader.read_material`, the
inverse, gives back the same properties. Every float written from a glTF number keeps the exact
double (:func:`burnish.tools.usd.conventions.set_exact`). This module holds the writer and the
names both directions share.
"""

from __future__ import annotations

import json

from burnish.scene.limits import reduce_angle
from burnish.tools.usd.conventions import JSON_KEY, fallback_roughness, khr_to_transform2d, set_exact, st_name
from burnish.tools.usd.registry import NODE_ID, RENDER_CONTEXT
from burnish.tools.validate.report import EXTENSION, KHR_MATERIALS_ANISOTROPY, KHR_TEXTURE_TRANSFORM

KHR_MATERIALS_EMISSIVE_STRENGTH = "KHR_materials_emissive_strength"
PREVIEW_SURFACE = "UsdPreviewSurface"
UV_TEXTURE = "UsdUVTexture"
TRANSFORM_2D = "UsdTransform2d"
PRIMVAR_READER = "UsdPrimvarReader_float2"
NODE_PRIM, PREVIEW_PRIM = "ScratchedAnisotropy", "PreviewSurface"

# glTF sampler wrap modes ⇄ UsdUVTexture wrapS/wrapT tokens.
WRAP_TO_USD = {10497: "repeat", 33071: "clamp", 33648: "mirror"}
WRAP_FROM_USD = {"repeat": 10497, "clamp": 33071, "mirror": 33648}
# Normal maps and the scratch map: n = 2c − 1 (spec eq. (18)); UsdUVTexture returns scale·c + bias.
SIGNED_SCALE, SIGNED_BIAS = (2.0, 2.0, 2.0, 1.0), (-1.0, -1.0, -1.0, 0.0)
# Properties of the extension object and the node inputs that hold them (CONTRACT.md "USD binding").
EXTENSION_INPUTS = {"distribution": "distribution", "exponents": "exponents", "wardRoughness": "wardRoughness",
                    "rotation": "rotation", "deformation": "deformation", "energyConserving": "energyConserving"}
KNOWN_EXTENSION_PROPERTIES = set(EXTENSION_INPUTS) | {"scratchTexture"}
SUPPORTED_MATERIAL_EXTENSIONS = {EXTENSION, KHR_MATERIALS_ANISOTROPY, KHR_MATERIALS_EMISSIVE_STRENGTH}
ANISOTROPY_KEY = f"gltf:{KHR_MATERIALS_ANISOTROPY}"  # Material customData: the KHR object, verbatim JSON
# KHR anisotropyTexture (spec §5.2, §5.7): UsdUVTexture "AnisotropyTexture" into the node's
# inputs:anisotropyTexture, decoded (2r − 1, 2g − 1, b). A texture whose every texel has the same
# (r, g) holds one direction: its angle is folded into inputs:anisotropyRotation and the texture's
# scale/bias pass only b (the strength mask), with the angle kept in the Material's customData.
ANISOTROPY_PRIM = "AnisotropyTexture"
ANISOTROPY_SCALE, ANISOTROPY_BIAS = (2.0, 2.0, 1.0, 1.0), (-1.0, -1.0, 0.0, 0.0)
FOLDED_SCALE, FOLDED_BIAS = (0.0, 0.0, 1.0, 1.0), (1.0, 0.0, 0.0, 0.0)
FOLD_KEY = "gltf:anisotropyDirectionFolded"        # Material customData: the folded angle, radians


def _types():
    from pxr import Sdf

    T = Sdf.ValueTypeNames
    return {"distribution": T.Token, "exponents": T.Float2, "wardRoughness": T.Float2, "rotation": T.Float,
            "deformation": T.Token, "energyConserving": T.Bool, "scratchTexture": T.Float3,
            "scratchScale": T.Float, "diffuseColor": T.Color3f, "metallic": T.Float, "roughness": T.Float,
            "normal": T.Normal3f, "occlusion": T.Float, "emissiveColor": T.Color3f, "opacity": T.Float,
            "opacityThreshold": T.Float, "anisotropyStrength": T.Float, "anisotropyRotation": T.Float, "anisotropyTexture": T.Float3}


# ==================================================================== glTF → USD


class _Network:
    """Builds the texture, transform and primvar-reader shaders of one Material."""

    def __init__(self, stage, path, image_asset, samplers: list, textures: list, warn):
        self.stage, self.path, self.image_asset = stage, path, image_asset
        self.samplers, self.textures, self.warn = samplers, textures, warn
        self.readers: dict[int, object] = {}

    def reader(self, texcoord: int):
        from pxr import Sdf, UsdShade

        if texcoord not in self.readers:
            shader = UsdShade.Shader.Define(self.stage, self.path.AppendChild(f"TexCoord{texcoord}"))
            shader.SetShaderId(PRIMVAR_READER)
            shader.CreateInput("varname", Sdf.ValueTypeNames.String).Set(st_name(texcoord))
            self.readers[texcoord] = shader.CreateOutput("result", Sdf.ValueTypeNames.Float2)
        return self.readers[texcoord]

    def texture(self, slot: str, info: dict, *, color_space: str, scale, bias=(0.0, 0.0, 0.0, 0.0),
                exact_scale=None, scale_forward=None):
        """The UsdUVTexture ``<slot>Texture`` for the textureInfo ``info``; returns the shader."""
        from pxr import Gf, Sdf, UsdShade

        T = Sdf.ValueTypeNames
        texture = self.textures[info["index"]]
        shader = UsdShade.Shader.Define(self.stage, self.path.AppendChild(f"{slot}Texture"))
        shader.SetShaderId(UV_TEXTURE)
        shader.CreateInput("file", T.Asset).Set(self.image_asset(texture["source"]))
        shader.CreateInput("sourceColorSpace", T.Token).Set(color_space)
        sampler = self.samplers[texture["sampler"]] if "sampler" in texture else {}
        shader.CreateInput("wrapS", T.Token).Set(WRAP_TO_USD[sampler.get("wrapS", 10497)])
        shader.CreateInput("wrapT", T.Token).Set(WRAP_TO_USD[sampler.get("wrapT", 10497)])
        # UsdUVTexture has no filter inputs, and the primvar reader holds only the effective
        # texCoord: both are kept verbatim for the glTF round trip.
        kept = {key: sampler[key] for key in ("magFilter", "minFilter") if key in sampler}
        if "texCoord" in info:
            kept["texCoord"] = info["texCoord"]
        if kept:
            shader.GetPrim().SetCustomDataByKey(JSON_KEY, json.dumps(kept, sort_keys=True))
        scale_input = shader.CreateInput("scale", T.Float4)
        if exact_scale is not None:
            set_exact(scale_input, Gf.Vec4f(*scale), exact_scale)
        else:
            scale_input.Set(Gf.Vec4f(*scale))
        shader.CreateInput("bias", T.Float4).Set(Gf.Vec4f(*bias))
        st = shader.CreateInput("st", T.Float2)
        texcoord = info.get("texCoord", 0)
        transform = (info.get("extensions") or {}).get(KHR_TEXTURE_TRANSFORM)
        if transform is not None:
            texcoord = transform.get("texCoord", texcoord)
            st.ConnectToSource(self._transform2d(slot, transform, self.reader(texcoord)))
        else:
            st.ConnectToSource(self.reader(texcoord))
        for name in ("rgb", "r", "g", "b", "a"):
            shader.CreateOutput(name, T.Float3 if name == "rgb" else T.Float)
        extras = set(info) - {"index", "texCoord", "scale", "strength", "extensions"}
        extensions = set(info.get("extensions") or {}) - {KHR_TEXTURE_TRANSFORM}
        for name in sorted(extras | extensions):
            self.warn(f"{slot[0].lower() + slot[1:]}Texture: {name} is not converted")
        return shader

    def _transform2d(self, slot: str, transform: dict, source):
        from pxr import Gf, Sdf, UsdShade

        T = Sdf.ValueTypeNames
        shader = UsdShade.Shader.Define(self.stage, self.path.AppendChild(f"{slot}Transform"))
        shader.SetShaderId(TRANSFORM_2D)
        translation, degrees, scale = khr_to_transform2d(transform.get("offset", (0.0, 0.0)),
                                                         reduce_angle(transform.get("rotation", 0.0)),
                                                         transform.get("scale", (1.0, 1.0)))
        shader.CreateInput("in", T.Float2).ConnectToSource(source)
        shader.CreateInput("translation", T.Float2).Set(Gf.Vec2f(*translation))
        shader.CreateInput("rotation", T.Float).Set(degrees)
        shader.CreateInput("scale", T.Float2).Set(Gf.Vec2f(*scale))
        # The three inputs depend jointly on offset, rotation and scale: keep the KHR object
        # verbatim (its texCoord is the reader's varname) and check it against all three on reading.
        kept = {key: transform[key] for key in ("offset", "rotation", "scale", "texCoord") if key in transform}
        shader.GetPrim().SetCustomDataByKey(JSON_KEY, json.dumps(kept, sort_keys=True))
        return shader.CreateOutput("result", T.Float2)


def write_material(stage, path, material: dict, *, image_asset, document: dict, warn, decoded=None) -> None:
    """Define the Material ``path`` from glTF material JSON (already validated).

    Parameters
    ----------
    stage : pxr.Usd.Stage
    path : pxr.Sdf.Path of the Material prim.
    material : the glTF ``materials[i]`` object.
    image_asset : callable ``image index -> str``, the asset path to write for ``images[i]``.
    document : the glTF document (for ``textures`` and ``samplers``).
    warn : callable taking a message about what is not converted (the caller adds the place).
    decoded : the loader's :class:`burnish.scene.model.Material` of it (decoded textures), or
        None; it tells whether an anisotropyTexture holds a constant direction.
    """
    from pxr import Gf, UsdShade

    types = _types()
    usd_material = UsdShade.Material.Define(stage, path)
    name = material.get("name")
    if isinstance(name, str) and name and name != path.name:
        usd_material.GetPrim().SetDisplayName(name)
    network = _Network(stage, path, image_asset, document.get("samplers", []), document.get("textures", []), warn)
    extensions = material.get("extensions") or {}
    for unknown in sorted(set(extensions) - SUPPORTED_MATERIAL_EXTENSIONS):
        warn(f"extension {unknown} is not converted")
    scratched = extensions.get(EXTENSION)
    anisotropy = extensions.get(KHR_MATERIALS_ANISOTROPY)
    pbr = material.get("pbrMetallicRoughness") or {}
    base = pbr.get("baseColorFactor", [1.0, 1.0, 1.0, 1.0])
    metallic = pbr.get("metallicFactor", 1.0)
    roughness = pbr.get("roughnessFactor", 1.0)
    strength = (extensions.get(KHR_MATERIALS_EMISSIVE_STRENGTH) or {}).get("emissiveStrength", 1.0)
    emissive_factor = material.get("emissiveFactor", [0.0, 0.0, 0.0])
    emissive_exact = [*emissive_factor, strength]
    emissive = [channel * strength for channel in emissive_factor]
    alpha_mode = material.get("alphaMode", "OPAQUE")

    # Textures (shared by both surfaces).
    base_texture = mr_texture = normal_texture = occlusion_texture = emissive_texture = None
    if "baseColorTexture" in pbr:
        base_texture = network.texture("BaseColor", pbr["baseColorTexture"], color_space="sRGB", scale=base,
                                       exact_scale=base)
    if "metallicRoughnessTexture" in pbr:
        mr_exact = [metallic, roughness]
        mr_texture = network.texture("MetallicRoughness", pbr["metallicRoughnessTexture"], color_space="raw",
                                     scale=(1.0, roughness, metallic, 1.0), exact_scale=mr_exact)
    if "normalTexture" in material:
        s = material["normalTexture"].get("scale", 1.0)
        normal_texture = network.texture("Normal", material["normalTexture"], color_space="raw",
                                         scale=(2 * s, 2 * s, 2.0, 1.0), bias=(-s, -s, -1.0, 0.0), exact_scale=s)
    if "occlusionTexture" in material:
        k = material["occlusionTexture"].get("strength", 1.0)
        occlusion_texture = network.texture("Occlusion", material["occlusionTexture"], color_space="raw",
                                            scale=(k, k, k, 1.0), bias=(1 - k, 1 - k, 1 - k, 0.0), exact_scale=k)
    if "emissiveTexture" in material:
        emissive_texture = network.texture("Emissive", material["emissiveTexture"], color_space="sRGB",
                                           scale=(*emissive, 1.0), exact_scale=emissive_exact)

    node_shader = None   # the extension's node always gets inputs:roughness (see read_material)

    def core_inputs(shader, *, only_present: bool, roughness_value, roughness_texture: bool):
        """diffuseColor, metallic, roughness, normal, occlusion, emissiveColor on ``shader``."""
        present = {"diffuseColor": "baseColorFactor" in pbr or base_texture is not None,
                   "metallic": "metallicFactor" in pbr or mr_texture is not None,
                   "roughness": "roughnessFactor" in pbr or (mr_texture is not None and roughness_texture),
                   "emissiveColor": "emissiveFactor" in material or emissive_texture is not None}
        if not only_present or present["diffuseColor"]:
            diffuse = shader.CreateInput("diffuseColor", types["diffuseColor"])
            set_exact(diffuse, Gf.Vec3f(*base[:3]), base)
            if base_texture is not None:
                diffuse.ConnectToSource(base_texture.GetOutput("rgb"))
        if not only_present or present["metallic"]:
            value = shader.CreateInput("metallic", types["metallic"])
            set_exact(value, metallic, metallic)
            if mr_texture is not None:
                value.ConnectToSource(mr_texture.GetOutput("b"))
        if not only_present or present["roughness"] or shader is node_shader:
            value = shader.CreateInput("roughness", types["roughness"])
            set_exact(value, roughness_value, roughness_value)
            if mr_texture is not None and roughness_texture:
                value.ConnectToSource(mr_texture.GetOutput("g"))
        if normal_texture is not None:
            shader.CreateInput("normal", types["normal"]).ConnectToSource(normal_texture.GetOutput("rgb"))
        if occlusion_texture is not None:
            shader.CreateInput("occlusion", types["occlusion"]).ConnectToSource(occlusion_texture.GetOutput("r"))
        if not only_present or present["emissiveColor"]:
            value = shader.CreateInput("emissiveColor", types["emissiveColor"])
            set_exact(value, Gf.Vec3f(*emissive), emissive_exact)
            if emissive_texture is not None:
                value.ConnectToSource(emissive_texture.GetOutput("rgb"))

    # The universal fallback: UsdPreviewSurface.
    preview = UsdShade.Shader.Define(stage, path.AppendChild(PREVIEW_PRIM))
    preview.SetShaderId(PREVIEW_SURFACE)
    distribution = (scratched or {}).get("distribution", "ashikhmin-shirley")
    if scratched is not None and distribution != "ggx":
        preview_roughness = fallback_roughness(distribution, scratched.get("exponents", (100.0, 100.0)),
                                               scratched.get("wardRoughness", (0.2, 0.2)), roughness)
        core_inputs(preview, only_present=False, roughness_value=preview_roughness, roughness_texture=False)
    else:
        core_inputs(preview, only_present=False, roughness_value=roughness, roughness_texture=True)
    if alpha_mode != "OPAQUE":
        opacity = preview.CreateInput("opacity", types["opacity"])
        set_exact(opacity, base[3], base[3])
        if base_texture is not None:
            opacity.ConnectToSource(base_texture.GetOutput("a"))
        threshold = preview.CreateInput("opacityThreshold", types["opacityThreshold"])
        if alpha_mode == "MASK":
            cutoff = material.get("alphaCutoff", 0.5)
            if cutoff <= 0:
                warn(f"alphaMode MASK with alphaCutoff {cutoff} reads back as BLEND (UsdPreviewSurface "
                     "opacityThreshold 0 means no masking)")
            set_exact(threshold, cutoff, cutoff)
        else:
            threshold.Set(0.0)
    usd_material.CreateSurfaceOutput().ConnectToSource(preview.CreateOutput("surface", types["distribution"]))

    anisotropy_texture, fold = None, None
    if anisotropy is not None:
        kept = {key: value for key, value in anisotropy.items() if key != "anisotropyTexture"}
        if "anisotropyTexture" in anisotropy:
            fold = constant_direction(decoded)
            scale, bias = (FOLDED_SCALE, FOLDED_BIAS) if fold is not None else (ANISOTROPY_SCALE, ANISOTROPY_BIAS)
            anisotropy_texture = network.texture("Anisotropy", anisotropy["anisotropyTexture"], color_space="raw",
                                                 scale=scale, bias=bias)
            if fold is not None:
                usd_material.GetPrim().SetCustomDataByKey(FOLD_KEY, fold)
        usd_material.GetPrim().SetCustomDataByKey(ANISOTROPY_KEY, json.dumps(kept, sort_keys=True))
        if scratched is None:
            warn(f"{KHR_MATERIALS_ANISOTROPY} has no UsdPreviewSurface input: kept in customData (and its "
                 f"texture in {ANISOTROPY_PRIM}) for the glTF round trip; USD renderers ignore it")

    if scratched is None:
        return
    # The extension's node, on its render context.
    node = UsdShade.Shader.Define(stage, path.AppendChild(NODE_PRIM))
    node.SetShaderId(NODE_ID)
    for key, name in EXTENSION_INPUTS.items():
        if key not in scratched:
            continue
        value = scratched[key]
        attribute = node.CreateInput(name, types[name])
        if isinstance(value, (str, bool)):
            attribute.Set(value)
        elif isinstance(value, list):
            set_exact(attribute, Gf.Vec2f(*value), value)
        elif key == "rotation":   # float32 input: the same angle in [−π, π] (2^64 rad does not fit)
            set_exact(attribute, reduce_angle(value), value)
        else:
            set_exact(attribute, float(value), value)
    for unknown in sorted(set(scratched) - KNOWN_EXTENSION_PROPERTIES):
        warn(f"{EXTENSION} property {unknown!r} is not a node input and is not converted")
    info = scratched.get("scratchTexture")
    if info is not None:
        texture = network.texture("Scratch", info, color_space="raw", scale=SIGNED_SCALE, bias=SIGNED_BIAS)
        node.CreateInput("scratchTexture", types["scratchTexture"]).ConnectToSource(texture.GetOutput("rgb"))
        if "scale" in info:
            set_exact(node.CreateInput("scratchScale", types["scratchScale"]), info["scale"], info["scale"])
    node_shader = node
    core_inputs(node, only_present=True, roughness_value=roughness, roughness_texture=True)
    if anisotropy is not None:
        if "anisotropyStrength" in anisotropy:
            value = anisotropy["anisotropyStrength"]
            set_exact(node.CreateInput("anisotropyStrength", types["anisotropyStrength"]), value, value)
        if "anisotropyRotation" in anisotropy or fold is not None:
            value = anisotropy.get("anisotropyRotation", 0.0)
            # float32 input: the same angle in [−π, π]; the glTF number stays exact in customData.
            set_exact(node.CreateInput("anisotropyRotation", types["anisotropyRotation"]),
                      reduce_angle(value + (fold or 0.0)), value)
        if anisotropy_texture is not None:
            node.CreateInput("anisotropyTexture", types["anisotropyTexture"]).ConnectToSource(
                anisotropy_texture.GetOutput("rgb"))
    usd_material.CreateSurfaceOutput(RENDER_CONTEXT).ConnectToSource(
        node.CreateOutput("surface", types["distribution"]))


def constant_direction(decoded) -> float | None:
    """The angle atan2(2g − 1, 2r − 1) when every texel of the material's anisotropyTexture has the
    same (r, g) codes, else None (also without a decoded material or texture)."""
    import math

    import numpy as np

    texture = getattr(getattr(decoded, "anisotropy", None), "texture", None)
    if texture is None:
        return None
    image = texture.texture.image
    if image.ndim != 3 or image.shape[2] < 3:
        return None
    rg = image[..., :2].reshape(-1, 2)
    if not np.all(rg == rg[0]):
        return None
    top = 65535.0 if image.dtype == np.uint16 else 255.0
    x, y = (2.0 * float(c) / top - 1.0 for c in rg[0])
    if x == 0.0 and y == 0.0:
        return None          # a zero direction means the tangent (viewer and spec): nothing to fold
    return math.atan2(y, x)
