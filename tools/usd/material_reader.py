"""USD shading networks → glTF material JSON: the inverse of :func:`burnish.tools.usd.materials.write_material`.

:func:`read_material` reads the extension's node (on the ``scratchedAnisotropy`` render context)
and the UsdPreviewSurface fallback, also as other tools write them (any UsdPreviewSurface
material, interface connections through the Material); it returns glTF material JSON plus the
textures it refers to, which ``burnish convert`` writes out and ``burnish.scene.usd`` decodes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from burnish.scene.limits import reduce_angle
from burnish.tools.usd.conventions import (EXACT_KEY, JSON_KEY, as_float32, fallback_roughness, get_exact,
                                           kept_json, khr_to_transform2d, shortest_float32, texcoord_of,
                                           transform2d_to_khr)
from burnish.tools.usd.materials import (ANISOTROPY_BIAS, ANISOTROPY_KEY, ANISOTROPY_PRIM, ANISOTROPY_SCALE,
                                         EXTENSION_INPUTS, FOLD_KEY, FOLDED_BIAS, FOLDED_SCALE,
                                         KHR_MATERIALS_EMISSIVE_STRENGTH, PREVIEW_SURFACE, PRIMVAR_READER,
                                         SIGNED_BIAS, SIGNED_SCALE, TRANSFORM_2D, UV_TEXTURE, WRAP_FROM_USD)
from burnish.tools.usd.registry import NODE_ID, RENDER_CONTEXT
from burnish.tools.validate.report import EXTENSION, KHR_MATERIALS_ANISOTROPY, KHR_TEXTURE_TRANSFORM


@dataclass
class TextureSource:
    """One UsdUVTexture as a glTF texture: the image file and the sampler."""

    asset: str                     # the resolved path (a file, or ``package.usdz[inner.png]``)
    authored: str                  # the asset path as written, for messages
    wrap_s: int = 10497
    wrap_t: int = 10497
    filters: dict = field(default_factory=dict)   # magFilter/minFilter kept by burnish convert

    def key(self):
        return self.asset, self.wrap_s, self.wrap_t, tuple(sorted(self.filters.items()))


class TextureTable:
    """The textures the materials of one stage use, deduplicated, in first-use order."""

    def __init__(self):
        self.sources: list[TextureSource] = []
        self._index: dict = {}

    def add(self, source: TextureSource) -> int:
        key = source.key()
        if key not in self._index:
            self._index[key] = len(self.sources)
            self.sources.append(source)
        return self._index[key]


@dataclass
class InputSource:
    """What drives one input: a constant (``value``) or a texture output (``shader``, ``channel``)."""

    value: object = None
    shader: object = None          # a UsdShade.Shader (UsdUVTexture) or None
    channel: str = ""
    attribute: object = None       # the attribute holding ``value``


def input_source(shader, name: str, forward=None) -> InputSource:
    """Follow ``inputs:name`` of ``shader`` through interface connections to a value or a texture."""
    from pxr import UsdShade

    shader_input = shader.GetInput(name)
    if not shader_input:
        return InputSource()
    for attribute in shader_input.GetValueProducingAttributes():
        if UsdShade.Output.IsOutput(attribute):
            value = get_exact(shader_input.GetAttr(), forward) if shader_input.GetAttr().HasAuthoredValue() else None
            return InputSource(shader=UsdShade.Shader(attribute.GetPrim()),
                               channel=UsdShade.Output(attribute).GetBaseName(), value=value)
        if attribute.HasAuthoredValue():
            return InputSource(value=get_exact(attribute, forward), attribute=attribute)
    return InputSource()


def input_token(shader, name: str):
    """The authored value of a token/bool/string input (through interface connections), or None."""
    shader_input = shader.GetInput(name)
    if not shader_input:
        return None
    for attribute in shader_input.GetValueProducingAttributes():
        if attribute.HasAuthoredValue():
            return attribute.Get()
    return None


class NetworkReader:
    """Reads one Material's network into glTF material JSON."""

    def __init__(self, material, table: TextureTable, warn):
        self.material, self.table, self.warn = material, table, warn
        self.where = str(material.GetPath())

    def shader_id(self, shader) -> str:
        return str(shader.GetShaderId() or "") if shader else ""

    def texture_info(self, use: InputSource, slot: str) -> dict | None:
        """A glTF textureInfo for the UsdUVTexture behind ``use`` (None if it is no UsdUVTexture)."""
        shader = use.shader
        if self.shader_id(shader) != UV_TEXTURE:
            if shader:
                self.warn(f"<{shader.GetPath()}>: {slot} is driven by a {self.shader_id(shader) or 'non-shader'} "
                          "output, which is not converted (allowed: a UsdUVTexture)")
            return None
        file = shader.GetInput("file").Get() if shader.GetInput("file") else None
        if file is None or not file.path:
            self.warn(f"<{shader.GetPath()}>.inputs:file: {slot} has no file and is ignored")
            return None
        if not file.resolvedPath:
            self.warn(f"<{shader.GetPath()}>.inputs:file: {slot} file @{file.path}@ does not resolve and is ignored")
            return None
        source = TextureSource(asset=file.resolvedPath, authored=file.path)
        for axis in ("S", "T"):
            token = input_token(shader, f"wrap{axis}") or "useMetadata"
            if token not in WRAP_FROM_USD:
                self.warn(f"<{shader.GetPath()}>.inputs:wrap{axis}: {token!r} has no glTF equivalent; REPEAT is used "
                          "(allowed: repeat, clamp, mirror)")
            setattr(source, f"wrap_{axis.lower()}", WRAP_FROM_USD.get(token, 10497))
        prim = shader.GetPrim()
        kept = kept_json(prim.GetCustomDataByKey(JSON_KEY), f"<{prim.GetPath()}>") \
            if prim.HasCustomDataKey(JSON_KEY) else {}
        source.filters = {key: kept[key] for key in ("magFilter", "minFilter") if key in kept}
        info: dict = {"index": self.table.add(source)}
        texcoord, transform = self.st_source(shader, slot)
        overridden = transform is not None and transform.get("texCoord") == texcoord
        if overridden:
            if "texCoord" in kept:
                info["texCoord"] = kept["texCoord"]
        elif kept.get("texCoord") == texcoord or texcoord:
            info["texCoord"] = texcoord
        if transform is not None:
            if not overridden:
                transform.pop("texCoord", None)
            info["extensions"] = {KHR_TEXTURE_TRANSFORM: transform}
        return info

    def st_source(self, texture, slot: str):
        """(texcoord set, KHR_texture_transform object or None) of a UsdUVTexture's ``st``."""
        use = input_source(texture, "st")
        if self.shader_id(use.shader) == TRANSFORM_2D:
            transform = self.transform(use.shader)
            texcoord = self.reader_texcoord(input_source(use.shader, "in"), slot)
            return texcoord, transform
        return self.reader_texcoord(use, slot), None

    def reader_texcoord(self, use: InputSource, slot: str) -> int:
        if self.shader_id(use.shader) != PRIMVAR_READER:
            self.warn(f"{self.where}: {slot} st is not read from a primvar (UsdPrimvarReader_float2); "
                      "TEXCOORD_0 (st) is used")
            return 0
        varname = input_token(use.shader, "varname") or ""
        texcoord = texcoord_of(str(varname))
        if texcoord is None:
            self.warn(f"<{use.shader.GetPath()}>.inputs:varname: {varname!r} is not st or stN; TEXCOORD_0 (st) "
                      "is used")
            return 0
        return texcoord

    def transform(self, shader) -> dict:
        """KHR_texture_transform of a UsdTransform2d, exact when its kept glTF JSON still matches."""
        import numpy as np

        def value(name, default):
            shader_input = shader.GetInput(name)
            stored = shader_input.Get() if shader_input else None
            return tuple(stored) if hasattr(stored, "__len__") else (stored if stored is not None else default)

        translation, degrees = value("translation", (0.0, 0.0)), value("rotation", 0.0)
        scale = value("scale", (1.0, 1.0))
        prim = shader.GetPrim()
        if prim.HasCustomDataKey(JSON_KEY):
            kept = kept_json(prim.GetCustomDataByKey(JSON_KEY), f"<{prim.GetPath()}>")
            mapped = khr_to_transform2d(kept.get("offset", (0.0, 0.0)), kept.get("rotation", 0.0),
                                        kept.get("scale", (1.0, 1.0)))
            stored = np.array([*translation, degrees, *scale], np.float32)
            if np.array_equal(np.array([*mapped[0], mapped[1], *mapped[2]], np.float64).astype(np.float32), stored):
                return kept
        offset, rotation, scale = transform2d_to_khr(translation, degrees, scale)
        result = {}
        if offset != (0.0, 0.0):
            result["offset"] = [shortest_float32(v) if abs(v) > 1e-7 else 0.0 for v in offset]
        if rotation:
            result["rotation"] = rotation
        if tuple(scale) != (1.0, 1.0):
            result["scale"] = [shortest_float32(v) for v in scale]
        return result

    # ------------------------------------------------------------------ material

    def read(self, double_sided: bool) -> dict:
        material = self.material
        node = node_of(material)
        preview, _, _ = material.ComputeSurfaceSource()
        preview = preview if preview else None     # an invalid UsdShade.Shader is falsy, not None
        if preview is not None and self.shader_id(preview) != PREVIEW_SURFACE:
            self.warn(f"{self.where}: outputs:surface is a {self.shader_id(preview) or 'shader without info:id'}, "
                      "not a UsdPreviewSurface; it is not converted")
            preview = None
        prim = material.GetPrim()
        result: dict = {}
        name = prim.GetDisplayName() or prim.GetName()
        if name:
            result["name"] = name
        if node is None and preview is None:
            self.warn(f"{self.where}: no surface burnish reads (the {NODE_ID} node on outputs:{RENDER_CONTEXT}:surface "
                      f"or a UsdPreviewSurface on outputs:surface); the glTF default material is used")
            return result
        if node is None:
            for output in material.GetSurfaceOutputs():
                context = output.GetBaseName().rpartition(":")[0]
                if context and context != RENDER_CONTEXT:
                    self.warn(f"{self.where}: the {context} surface is not converted (only UsdPreviewSurface and "
                              f"the {NODE_ID} node)")
        surface = node or preview
        pbr: dict = {}
        self.base_color(surface, preview, pbr, result)
        self.metallic_roughness(surface, pbr)
        if pbr:
            result["pbrMetallicRoughness"] = pbr
        self.normal_occlusion_emissive(surface, result)
        if double_sided:
            result["doubleSided"] = True
        extensions: dict = {}
        kept_anisotropy = prim.GetCustomDataByKey(ANISOTROPY_KEY) if prim.HasCustomDataKey(ANISOTROPY_KEY) else None
        if node is not None:
            extensions[EXTENSION] = self.extension(node, result)
            extension = extensions[EXTENSION]
            distribution = extension.get("distribution", "ashikhmin-shirley")
            if "roughnessFactor" not in pbr and "metallicRoughnessTexture" not in pbr and distribution != "ggx":
                # A node without inputs:roughness (written by hand): the glTF fallback of spec eq. (40).
                pbr["roughnessFactor"] = fallback_roughness(distribution, extension.get("exponents", (100.0, 100.0)),
                                                            extension.get("wardRoughness", (0.2, 0.2)), 1.0)
                result["pbrMetallicRoughness"] = pbr
            fold = prim.GetCustomDataByKey(FOLD_KEY) if prim.HasCustomDataKey(FOLD_KEY) else 0.0
            anisotropy = {}
            strength = input_source(node, "anisotropyStrength")
            if strength.value is not None:
                anisotropy["anisotropyStrength"] = strength.value
            def folded(kept):
                return reduce_angle(kept + fold)

            rotation = input_source(node, "anisotropyRotation", forward=folded)
            if rotation.value is not None:
                value = rotation.value
                if fold and not kept_exactly(rotation.attribute, folded):
                    value = shortest_float32(value - fold)     # hand-edited: undo the fold on the stored value
                if value != 0.0 or "anisotropyRotation" in (kept_json(kept_anisotropy, f"<{self.where}>")
                                                            if kept_anisotropy is not None else {}):
                    anisotropy["anisotropyRotation"] = value
            if kept_anisotropy is not None:
                anisotropy = {**kept_json(kept_anisotropy, f"<{self.where}>"), **anisotropy}
            texture = self.anisotropy_texture(input_source(node, "anisotropyTexture"), bool(fold))
            if texture is not None:
                anisotropy["anisotropyTexture"] = texture
            if anisotropy:
                extensions[KHR_MATERIALS_ANISOTROPY] = anisotropy
        elif kept_anisotropy is not None:
            anisotropy = kept_json(kept_anisotropy, f"<{self.where}>")
            child = prim.GetChild(ANISOTROPY_PRIM)
            if child:
                from pxr import UsdShade

                texture = self.anisotropy_texture(InputSource(shader=UsdShade.Shader(child), channel="rgb"),
                                                  prim.HasCustomDataKey(FOLD_KEY))
                if texture is not None:
                    anisotropy["anisotropyTexture"] = texture
            extensions[KHR_MATERIALS_ANISOTROPY] = anisotropy
        if "emissiveStrength" in result:
            extensions[KHR_MATERIALS_EMISSIVE_STRENGTH] = {"emissiveStrength": result.pop("emissiveStrength")}
        if extensions:
            result["extensions"] = extensions
        return result

    def anisotropy_texture(self, use: InputSource, folded: bool) -> dict | None:
        """The KHR anisotropyTexture textureInfo behind ``use`` (spec §5.2), or None."""
        if use.shader is None:
            return None
        info = self.texture_info(use, "anisotropyTexture")
        if info is None:
            return None
        expected = (FOLDED_SCALE, FOLDED_BIAS) if folded else (ANISOTROPY_SCALE, ANISOTROPY_BIAS)
        for name, value in zip(("scale", "bias"), expected):
            stored = input_source(use.shader, name).value
            if stored is not None and tuple(stored) != value:
                self.warn(f"<{use.shader.GetPath()}>.inputs:{name}: {tuple(stored)} is not {value}; glTF decodes "
                          "anisotropyTexture as (2r - 1, 2g - 1, b) (spec §5.2)")
        if use.channel != "rgb":
            self.warn(f"<{use.shader.GetPath()}>: anisotropyTexture is read through outputs:{use.channel}, not rgb")
        return info

    def base_color(self, surface, preview, pbr: dict, result: dict) -> None:
        """baseColorFactor/Texture; alpha and alphaMode from the preview's opacity and opacityThreshold."""
        use = input_source(surface, "diffuseColor", forward=lambda kept: kept[:3])
        factor, alpha_known = None, False
        if use.shader is not None:
            info = self.texture_info(use, "diffuseColor")
            if info is not None:
                pbr["baseColorTexture"] = info
                scale = input_source(use.shader, "scale").value
                factor, alpha_known = list(scale) if scale is not None else [1.0, 1.0, 1.0, 1.0], True
        if factor is None and use.value is not None:
            factor, alpha_known = [*use.value[:3], use.value[3] if len(use.value) == 4 else 1.0], len(use.value) == 4
        alpha_mode = "OPAQUE"
        if preview is not None:
            opacity = input_source(preview, "opacity")
            threshold = input_source(preview, "opacityThreshold").value
            if opacity.value is not None and not alpha_known and opacity.shader is None:
                factor = [*(factor or [1.0, 1.0, 1.0])[:3], opacity.value]
            if opacity.shader is not None or opacity.value is not None:
                if threshold:
                    alpha_mode = "MASK"
                    result["alphaCutoff"] = threshold
                elif opacity.shader is not None or opacity.value < 1:
                    alpha_mode = "BLEND"
        if factor is not None and factor != [1.0, 1.0, 1.0, 1.0]:
            pbr["baseColorFactor"] = factor
        if alpha_mode != "OPAQUE":
            result["alphaMode"] = alpha_mode

    def metallic_roughness(self, surface, pbr: dict) -> None:
        metallic, roughness = input_source(surface, "metallic"), input_source(surface, "roughness")
        textured = [use for use in (metallic, roughness) if use.shader is not None]
        if textured:
            if len({str(use.shader.GetPath()) for use in textured}) > 1:
                self.warn(f"{self.where}: metallic and roughness read different textures; glTF packs both in one "
                          "metallicRoughnessTexture, the roughness texture is used")
            use = roughness if roughness.shader is not None else metallic
            info = self.texture_info(use, "metallicRoughnessTexture")
            if info is not None:
                pbr["metallicRoughnessTexture"] = info
                scale = input_source(use.shader, "scale", forward=lambda kept: (1.0, kept[1], kept[0], 1.0)).value
                if scale is not None and len(scale) == 2:       # the kept (metallic, roughness)
                    metallic.value, roughness.value = scale
                elif scale is not None:
                    metallic.value, roughness.value = scale[2], scale[1]
            for use, channel in ((metallic, "b"), (roughness, "g")):
                if use.shader is not None and use.channel != channel:
                    self.warn(f"{self.where}: reads {use.channel!r} of {use.shader.GetPath()} where glTF reads "
                              f"{channel!r}; the glTF channel is used")
        if metallic.value is not None:
            pbr["metallicFactor"] = metallic.value
        if roughness.value is not None:
            pbr["roughnessFactor"] = roughness.value

    def normal_occlusion_emissive(self, surface, result: dict) -> None:
        normal = input_source(surface, "normal")
        if normal.shader is not None:
            info = self.texture_info(normal, "normal")
            if info is not None:
                scale = input_source(normal.shader, "scale", forward=lambda s: (2 * s, 2 * s, 2.0, 1.0)).value
                s = scale if not hasattr(scale, "__len__") else (scale[0] / 2 if scale else 1.0)
                if s != 1.0:
                    info["scale"] = s
                result["normalTexture"] = info
        occlusion = input_source(surface, "occlusion")
        if occlusion.shader is not None:
            info = self.texture_info(occlusion, "occlusion")
            if info is not None:
                scale = input_source(occlusion.shader, "scale", forward=lambda k: (k, k, k, 1.0)).value
                k = scale if not hasattr(scale, "__len__") else (scale[0] if scale else 1.0)
                if k != 1.0:
                    info["strength"] = k
                result["occlusionTexture"] = info
        # Kept exactly: (emissiveFactor, emissiveStrength); stored: their product.
        def forward(kept):
            return [kept[0] * kept[3], kept[1] * kept[3], kept[2] * kept[3]]

        emissive = input_source(surface, "emissiveColor", forward=forward)
        value = emissive.value
        if emissive.shader is not None:
            info = self.texture_info(emissive, "emissiveColor")
            if info is not None:
                result["emissiveTexture"] = info
                value = input_source(emissive.shader, "scale", forward=lambda kept: [*forward(kept), 1.0]).value
        if value is None:
            return
        factor, strength = list(value[:3]), (value[3] if len(value) == 4 else 1.0)
        peak = max(factor)
        if strength == 1.0 and peak > 1.0:   # HDR emission authored in USD: glTF factors stop at 1
            factor, strength = [shortest_float32(channel / peak) for channel in factor], peak
        if factor != [0.0, 0.0, 0.0]:
            result["emissiveFactor"] = factor
        if strength != 1.0:
            result["emissiveStrength"] = strength

    def extension(self, node, result: dict) -> dict:
        extension: dict = {}
        for key, name in EXTENSION_INPUTS.items():
            if key in ("distribution", "deformation"):
                value = input_token(node, name)
                if value is not None:
                    extension[key] = str(value)
            elif key == "energyConserving":
                value = input_token(node, name)
                if value is not None:
                    extension[key] = bool(value)
            else:
                use = input_source(node, name)
                if use.shader is not None:
                    self.warn(f"<{node.GetPath()}>.inputs:{name}: a connection is not converted (glTF has a number)")
                if use.value is not None:
                    extension[key] = list(use.value) if hasattr(use.value, "__len__") else use.value
        scratch = input_source(node, "scratchTexture")
        if scratch.shader is not None:
            info = self.texture_info(scratch, "scratchTexture")
            if info is not None:
                self.check_scratch_decode(scratch)
                scale = input_source(node, "scratchScale").value
                if scale is not None:
                    info["scale"] = scale
                extension["scratchTexture"] = info
        return extension

    def check_scratch_decode(self, scratch: InputSource) -> None:
        texture = scratch.shader
        space = input_token(texture, "sourceColorSpace") or "auto"
        if space != "raw":
            self.warn(f"<{texture.GetPath()}>.inputs:sourceColorSpace: the scratch map is {space!r}; glTF reads it "
                      "as linear data (allowed: raw)")
        for name, expected in (("scale", SIGNED_SCALE), ("bias", SIGNED_BIAS)):
            value = input_source(texture, name).value
            if value is not None and tuple(value) != expected:
                self.warn(f"<{texture.GetPath()}>.inputs:{name}: {tuple(value)} is not {expected}; glTF decodes the "
                          "scratch map as 2c − 1 (spec eq. (18))")
        if scratch.channel != "rgb":
            self.warn(f"<{texture.GetPath()}>: the scratch map is read through outputs:{scratch.channel}, not rgb")


def kept_exactly(attribute, forward) -> bool:
    """Whether ``attribute``'s kept glTF number, mapped by ``forward``, is what it stores (see get_exact)."""
    import numpy as np

    if attribute is None or not attribute.HasCustomDataKey(EXACT_KEY):
        return False
    return bool(np.array_equal(as_float32(forward(float(attribute.GetCustomDataByKey(EXACT_KEY)))),
                               as_float32(attribute.Get())))


def read_material(material, table: TextureTable, *, double_sided: bool = False, warn) -> dict:
    """glTF material JSON for a ``UsdShade.Material``; its textures are added to ``table``.

    The extension's node (on the ``scratchedAnisotropy`` render context) wins over the
    UsdPreviewSurface, which still gives the alpha mode and opacity (the node has no opacity
    input). ``double_sided`` says whether a mesh bound to the material is double-sided (a Mesh
    property in USD, a material property in glTF). ``warn`` receives what is not converted.
    """
    return NetworkReader(material, table, warn).read(double_sided)


def node_of(material):
    """The extension's node of a ``UsdShade.Material``, or None."""
    node, _, _ = material.ComputeSurfaceSource(RENDER_CONTEXT)
    return node if node and str(node.GetShaderId() or "") == NODE_ID else None
