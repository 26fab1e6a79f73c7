"""``burnish validate`` for USD stages: usd-core's UsdValidation validators plus the spec's rules.

1. Every validator usd-core registers (``UsdValidation.ValidationRegistry``: composition,
   stage metadata, UsdGeom, UsdShade — ShaderSdrCompliance checks the node's input types
   against its Sdr definition, which is registered first — UsdLux, usdz packaging, …).
2. The rules the glTF validator applies, restated for USD (spec "USD binding"):

   - no NaN or ±Infinity in any authored attribute value or time sample;
   - the extension node's inputs in range: the node's values are read into the glTF extension
     object and checked against its JSON Schema, so the messages and ranges are the glTF ones
     (``-3 is below 0 (allowed: 0 … 100000)``), and the warnings too (properties of another
     distribution, a nonzero rotation with ggx);
   - ``inputs:scratchTexture`` comes from a UsdUVTexture's ``outputs:rgb`` with
     ``sourceColorSpace`` "raw", ``scale`` (2, 2, 2, 1) and ``bias`` (−1, −1, −1, 0);
   - every UsdUVTexture file resolves;
   - every Mesh bound to a material that uses the node (directly or through a GeomSubset) has
     normals, ``primvars:tangents`` (float3[]) and ``primvars:bitangentSigns`` (float[]) with
     the normals' interpolation and the right number of values, and the ``st`` primvar that
     the scratch map reads;
   - a material with the node and no UsdPreviewSurface on ``outputs:surface`` is a warning
     (renderers that do not know the node draw it without a material).

Each problem is a :class:`~burnish.tools.validate.rules.Diagnostic` whose ``pointer`` names the prim
and attribute: ``scene.usda: </World/Plate/Mesh>.primvars:tangents: missing (the material
</Looks/Metal> uses EXT_materials_scratched_anisotropy)``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from burnish.tools.usd.conventions import BITANGENT_SIGNS, TANGENTS, get_exact, st_name
from burnish.tools.usd.material_reader import NetworkReader, input_source, input_token, node_of
from burnish.tools.usd.materials import EXTENSION_INPUTS, PREVIEW_SURFACE, SIGNED_BIAS, SIGNED_SCALE, UV_TEXTURE
from burnish.tools.usd.registry import NODE_ID
from burnish.tools.validate.report import Diagnostic, ERROR, EXTENSION, WARNING
from burnish.tools.validate.schema import validate_extension_object

FLOAT_TYPES = ("float", "double", "half")      # scalar types of Sdf value type names
# glTF extension property → node input (the rest are named the same, EXTENSION_INPUTS).
POINTER_INPUTS = {"scratchTexture": "scratchTexture", **EXTENSION_INPUTS}


def validate_stage(path: str | Path, *, file: str | None = None) -> list[Diagnostic]:
    """All checks of one USD file; ``file`` names it in the diagnostics (default: ``str(path)``)."""
    from burnish.tools.usd.registry import register_shader_node

    file = str(path) if file is None else file
    register_shader_node()
    from burnish.scene.confine import Budget, BudgetError, ConfinementError
    from burnish.scene.usd.confine import open_confined_stage

    try:   # the loader's own rule for layers (burnish.scene.usd.confine): what it refuses, validate refuses
        budget = Budget()
        stage = open_confined_stage(Path(path), file, budget)
    except (ConfinementError, BudgetError) as error:
        return [Diagnostic(ERROR, file, "", str(error))]
    except RuntimeError as error:
        return [Diagnostic(ERROR, file, "", f"cannot open the USD stage: {error}")]
    checker = _Checker(stage, file)
    checker.folder = Path(path).resolve().parent
    checker.usd_validators()
    checker.non_finite()
    checker.materials()
    if not any(d.severity == ERROR for d in checker.diagnostics):   # the loader's own checks
        from burnish.tools.validate.core import usd_loader_diagnostics

        checker.diagnostics += usd_loader_diagnostics(Path(path), file=file, opened=(stage, budget))
    return checker.diagnostics


def _site(prim_path, attribute: str | None = None) -> str:
    return f"<{prim_path}>" + (f".{attribute}" if attribute else "")


class _Checker:
    def __init__(self, stage, file: str):
        self.stage, self.file = stage, file
        self.diagnostics: list[Diagnostic] = []

    def add(self, severity: str, pointer: str, message: str) -> None:
        diagnostic = Diagnostic(severity, self.file, pointer, message)
        if diagnostic not in self.diagnostics:
            self.diagnostics.append(diagnostic)

    # ------------------------------------------------------------ usd-core

    def usd_validators(self) -> None:
        from pxr import UsdValidation

        validators = UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
        severities = {UsdValidation.ValidationErrorType.Error: ERROR, UsdValidation.ValidationErrorType.Warn: WARNING,
                      UsdValidation.ValidationErrorType.Info: WARNING}
        for error in UsdValidation.ValidationContext(validators).Validate(self.stage):
            if error.HasNoError():
                continue
            pointer = ""
            for site in error.GetSites():
                if site.IsProperty():
                    prop = site.GetProperty()
                    pointer = _site(prop.GetPrimPath(), prop.GetName())
                    break
                if site.IsPrim():
                    pointer = _site(site.GetPrim().GetPath())
                    break
            validator = error.GetValidator()
            name = validator.GetMetadata().name if validator else error.GetName()
            prefix = "info: " if error.GetType() == UsdValidation.ValidationErrorType.Info else ""
            self.add(severities.get(error.GetType(), WARNING), pointer,
                     f"{prefix}{error.GetMessage().strip()} [{name}]")

    # ------------------------------------------------------------ NaN/Inf

    def non_finite(self) -> None:
        from pxr import Usd

        for prim in Usd.PrimRange.Stage(self.stage, Usd.TraverseInstanceProxies(Usd.PrimAllPrimsPredicate)):
            for attribute in prim.GetAuthoredAttributes():
                if not _is_float_type(attribute.GetTypeName()):
                    continue
                samples = [("", attribute.Get(Usd.TimeCode.Default()))]
                samples += [(f" at time {t:g}", attribute.Get(t)) for t in attribute.GetTimeSamples()]
                for when, value in samples:
                    if value is None:
                        continue
                    values = _numbers(value)
                    bad = np.flatnonzero(~np.isfinite(values.reshape(-1)))
                    if len(bad):
                        width = int(np.prod(values.shape[1:])) if values.ndim > 1 else 1
                        element = f"[{bad[0] // width}]" if values.ndim >= 1 and values.size > 1 else ""
                        shown = values.reshape(-1)[bad[0]]
                        self.add(ERROR, _site(prim.GetPath(), attribute.GetName()) + element,
                                 f"{_finite_text(shown)} is not a finite number{when} (allowed: finite numbers)")
                        break

    # ----------------------------------------------------------- materials

    def materials(self) -> None:
        from pxr import Usd, UsdShade

        predicate = Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)
        prims = list(Usd.PrimRange.Stage(self.stage, predicate))
        for prim in prims:
            if prim.IsA(UsdShade.Shader) and UsdShade.Shader(prim).GetShaderId() == UV_TEXTURE:
                self.texture_file(UsdShade.Shader(prim))
        users: dict[str, tuple] = {}
        for prim in prims:
            if prim.IsA(UsdShade.Material):
                material = UsdShade.Material(prim)
                node = node_of(material)
                if node is not None:
                    users[str(prim.GetPath())] = (material, node, self.node(material, node))
        if users:
            self.meshes(prims, users)

    def texture_file(self, texture) -> None:
        file_input = texture.GetInput("file")
        asset = file_input.Get() if file_input else None
        where = _site(texture.GetPath(), "inputs:file")
        if asset is None or not asset.path:
            self.add(ERROR, where, "no file (a UsdUVTexture needs inputs:file)")
        elif not asset.resolvedPath:
            self.add(ERROR, where, f"@{asset.path}@ does not resolve (the file is missing)")
        else:
            from burnish.scene.confine import ConfinementError
            from burnish.scene.usd.confine import check_texture

            try:   # the loader's rule for texture files
                check_texture(asset.resolvedPath, asset.path, self.folder)
            except ConfinementError as error:
                self.add(ERROR, where, str(error))

    def node(self, material, node) -> str | None:
        """Check the node's inputs and scratch map; returns the primvar the scratch map reads."""
        from pxr import UsdShade

        where = node.GetPath()
        extension: dict = {}
        for key, name in EXTENSION_INPUTS.items():
            if key in ("distribution", "deformation", "energyConserving"):
                value = input_token(node, name)
                if value is not None:
                    extension[key] = value if key == "energyConserving" else str(value)
            else:
                shader_input = node.GetInput(name)
                if shader_input and shader_input.GetAttr().HasAuthoredValue():
                    value = get_exact(shader_input.GetAttr())
                    extension[key] = list(value) if isinstance(value, tuple) else value
        scale = node.GetInput("scratchScale")
        if scale and scale.GetAttr().HasAuthoredValue():
            extension["scratchTexture"] = {"index": 0, "scale": get_exact(scale.GetAttr())}
        # Non-finite values are reported once, by non_finite(), with their attribute.
        extension = {key: value for key, value in extension.items()
                     if all(not isinstance(v, float) or math.isfinite(v) for v in _flat(value))}
        for diagnostic in validate_extension_object(extension, file=self.file):
            tokens = diagnostic.pointer.split("/")[1:]
            pointer = _site(where, f"inputs:{POINTER_INPUTS.get(tokens[0], tokens[0])}") if tokens else _site(where)
            if tokens[:2] == ["scratchTexture", "scale"]:
                pointer = _site(where, "inputs:scratchScale")
            elif len(tokens) > 1:
                pointer += "".join(f"[{token}]" for token in tokens[1:])
            self.add(diagnostic.severity, pointer, diagnostic.message)
        if not self.fallback(material):
            self.add(WARNING, _site(material.GetPath(), "outputs:surface"),
                     f"no UsdPreviewSurface: renderers that do not know {NODE_ID} draw the material as their default")
        scratch = node.GetInput("scratchTexture")
        if not scratch or not scratch.HasConnectedSource():
            return None
        use = input_source(node, "scratchTexture")
        attr = _site(where, "inputs:scratchTexture")
        if use.shader is None or UsdShade.Shader(use.shader).GetShaderId() != UV_TEXTURE:
            self.add(ERROR, attr, "is not connected to a UsdUVTexture (allowed: a UsdUVTexture's outputs:rgb)")
            return None
        texture = use.shader
        if use.channel != "rgb":
            self.add(ERROR, attr, f"reads outputs:{use.channel} of <{texture.GetPath()}> (allowed: outputs:rgb)")
        space = input_token(texture, "sourceColorSpace") or "auto"
        if space != "raw":
            self.add(ERROR, _site(texture.GetPath(), "inputs:sourceColorSpace"),
                     f'"{space}" decodes the scratch map as colour (allowed: "raw"; spec eq. (18))')
        for name, expected in (("scale", SIGNED_SCALE), ("bias", SIGNED_BIAS)):
            value = input_source(texture, name).value
            value = tuple(value) if value is not None else ((1.0,) * 4 if name == "scale" else (0.0,) * 4)
            if value != expected:
                self.add(ERROR, _site(texture.GetPath(), f"inputs:{name}"),
                         f"{_tuple(value)} does not decode the scratch map to [−1, 1] (allowed: {_tuple(expected)})")
        warnings: list[str] = []
        texcoord, _ = NetworkReader(material, _NullTable(), warnings.append).st_source(texture, "scratchTexture")
        for warning in warnings:
            self.add(WARNING, _site(texture.GetPath(), "inputs:st"), warning.split(": ", 1)[-1])
        return st_name(texcoord)

    def fallback(self, material) -> bool:
        shader, _, _ = material.ComputeSurfaceSource()
        return bool(shader) and shader.GetShaderId() == PREVIEW_SURFACE

    def meshes(self, prims, users: dict) -> None:
        from pxr import UsdGeom, UsdShade

        for prim in prims:
            if not prim.IsA(UsdGeom.Mesh):
                continue
            binding = UsdShade.MaterialBindingAPI(prim)
            bound = [binding.ComputeBoundMaterial()[0]]
            bound += [UsdShade.MaterialBindingAPI(subset.GetPrim()).ComputeBoundMaterial()[0]
                      for subset in binding.GetMaterialBindSubsets()]
            for material in bound:
                if material and str(material.GetPath()) in users:
                    self.mesh(prim, str(material.GetPath()), users[str(material.GetPath())][2])

    def mesh(self, prim, material: str, scratch_primvar: str | None) -> None:
        from pxr import Sdf, UsdGeom

        mesh, primvars = UsdGeom.Mesh(prim), UsdGeom.PrimvarsAPI(prim)
        because = f"(the material <{material}> uses {EXTENSION})"
        normals = primvars.GetPrimvar("normals")
        if normals and normals.HasAuthoredValue():
            interpolation = normals.GetInterpolation()
        elif mesh.GetNormalsAttr().HasAuthoredValue():
            interpolation = mesh.GetNormalsInterpolation()
        else:
            interpolation = None
            self.add(ERROR, _site(prim.GetPath(), "normals"), f"missing {because}")
        counts = {"vertex": len(mesh.GetPointsAttr().Get() or ()), "varying": len(mesh.GetPointsAttr().Get() or ()),
                  "faceVarying": len(mesh.GetFaceVertexIndicesAttr().Get() or ()),
                  "uniform": len(mesh.GetFaceVertexCountsAttr().Get() or ()), "constant": 1}
        for name, type_name in ((TANGENTS, Sdf.ValueTypeNames.Float3Array),
                                (BITANGENT_SIGNS, Sdf.ValueTypeNames.FloatArray)):
            primvar = primvars.GetPrimvar(name.split(":", 1)[1])
            where = _site(prim.GetPath(), name)
            if not primvar or not primvar.HasAuthoredValue():
                self.add(ERROR, where, f"missing {because}")
                continue
            if primvar.GetTypeName() != type_name:
                self.add(ERROR, where, f"is {primvar.GetTypeName()} (allowed: {type_name}; CONTRACT.md USD binding)")
            if interpolation is not None and primvar.GetInterpolation() != interpolation:
                self.add(ERROR, where, f'interpolation "{primvar.GetInterpolation()}" differs from the normals\' '
                                       f'"{interpolation}"')
            size = len(primvar.ComputeFlattened() or ())
            expected = counts.get(primvar.GetInterpolation())
            if expected is not None and size != expected:
                self.add(ERROR, where, f"{size} values for {primvar.GetInterpolation()} interpolation "
                                       f"(expected {expected})")
        if scratch_primvar is not None:
            primvar = primvars.GetPrimvar(scratch_primvar)
            if not primvar or not primvar.HasAuthoredValue():
                self.add(ERROR, _site(prim.GetPath(), f"primvars:{scratch_primvar}"),
                         f"missing: the scratch map of <{material}> reads it")


class _NullTable:
    """A texture table that keeps nothing (the validator only needs the st chain)."""

    def add(self, source) -> int:
        return 0


def _is_float_type(type_name) -> bool:
    name = str(type_name.scalarType).lower()
    return any(name.startswith(prefix) for prefix in FLOAT_TYPES) or name.startswith(
        ("point", "normal", "vector", "color", "texcoord", "matrix", "quat", "frame"))


def _numbers(value) -> np.ndarray:
    """An attribute value as float64 numbers (quaternions as (real, i, j, k))."""
    try:
        return np.asarray(value, np.float64)
    except TypeError:
        if hasattr(value, "GetReal"):
            return np.array([value.GetReal(), *value.GetImaginary()], np.float64)
        return np.array([[q.GetReal(), *q.GetImaginary()] for q in value], np.float64).reshape(len(value), 4)


def _flat(value):
    if isinstance(value, dict):
        for item in value.values():
            yield from _flat(item)
    elif isinstance(value, (list, tuple)):
        for item in value:
            yield from _flat(item)
    else:
        yield value


def _finite_text(value: float) -> str:
    return "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")


def _tuple(values) -> str:
    return "(" + ", ".join(f"{v:g}" for v in values) + ")"
