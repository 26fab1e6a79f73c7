"""Tests of ``burnish validate`` on USD stages: usd-core's validators plus the spec's rules, by prim and attribute.

A clean converted stage has no errors; each broken variant (one edit of that stage) must give
exactly the message that names its prim path and attribute.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade

from burnish.tools.usd.convert import convert
from burnish.tools.usd.validate import validate_stage
from burnish.tools.tests.test_usd_loader import SAMPLE_ASSETS, featured
from burnish.viewer.tests.gltf_builder import scratched_quad

MATERIAL = "/World/Looks/Material_0"
NODE = f"{MATERIAL}/ScratchedAnisotropy"
MESH = "/World/quad/Mesh"


@pytest.fixture
def quad_stage(tmp_path):
    source = scratched_quad(tmp_path)
    target = tmp_path / "quad.usda"
    convert(source, target)
    return target


def errors(path) -> list[str]:
    return [d.format() for d in validate_stage(path, file="quad.usda") if d.severity == "error"]


def warnings(path) -> list[str]:
    return [d.format() for d in validate_stage(path, file="quad.usda") if d.severity == "warning"]


def edit(path, change) -> None:
    stage = Usd.Stage.Open(str(path))
    change(stage)
    stage.GetRootLayer().Save()


def test_converted_stage_has_no_errors_or_warnings(quad_stage):
    assert validate_stage(quad_stage) == []


def test_featured_stage_has_no_errors(tmp_path):
    target = tmp_path / "featured.usda"
    convert(featured(tmp_path), target)
    assert [d.format() for d in validate_stage(target) if d.severity == "error"] == []


@pytest.mark.parametrize("sample", SAMPLE_ASSETS, ids=lambda p: p.name)
def test_usd_twin_of_sample_has_no_errors(tmp_path, sample):
    target = tmp_path / f"{sample.stem}.usda"
    convert(sample, target)
    assert [d.format() for d in validate_stage(target) if d.severity == "error"] == []


def test_missing_tangents_name_the_mesh_and_the_material(quad_stage):
    edit(quad_stage, lambda stage: stage.GetPrimAtPath(MESH).RemoveProperty("primvars:tangents"))
    assert errors(quad_stage) == [f"quad.usda: <{MESH}>.primvars:tangents: missing (the material <{MATERIAL}> uses "
                                  "EXT_materials_scratched_anisotropy)"]


def test_tangent_interpolation_must_match_the_normals(quad_stage):
    def change(stage):
        primvar = UsdGeom.PrimvarsAPI(stage.GetPrimAtPath(MESH)).GetPrimvar("bitangentSigns")
        primvar.SetInterpolation(UsdGeom.Tokens.constant)
    edit(quad_stage, change)
    assert f'quad.usda: <{MESH}>.primvars:bitangentSigns: interpolation "constant" differs from the normals\' ' \
           '"vertex"' in errors(quad_stage)


def test_exponent_out_of_range_gives_the_gltf_message_at_the_input(quad_stage):
    edit(quad_stage, lambda stage: UsdShade.Shader(stage.GetPrimAtPath(NODE)).GetInput("exponents").Set(
        Gf.Vec2f(400, -3)))
    assert errors(quad_stage) == [f"quad.usda: <{NODE}>.inputs:exponents[1]: -3 is below 0 (allowed: 0 … 100000)"]


def test_unknown_distribution_token(quad_stage):
    edit(quad_stage, lambda stage: UsdShade.Shader(stage.GetPrimAtPath(NODE)).CreateInput(
        "distribution", Sdf.ValueTypeNames.Token).Set("beckmann"))
    (message,) = errors(quad_stage)
    assert message.startswith(f"quad.usda: <{NODE}>.inputs:distribution: \"beckmann\" is not one of")


def test_nan_anywhere_is_an_error_at_its_attribute(quad_stage):
    edit(quad_stage, lambda stage: UsdShade.Shader(stage.GetPrimAtPath(NODE)).CreateInput(
        "rotation", Sdf.ValueTypeNames.Float).Set(float("nan")))
    assert errors(quad_stage) == [f"quad.usda: <{NODE}>.inputs:rotation: NaN is not a finite number "
                                  "(allowed: finite numbers)"]


def test_infinite_point_is_an_error_with_its_index(quad_stage):
    def change(stage):
        points = UsdGeom.Mesh(stage.GetPrimAtPath(MESH)).GetPointsAttr()
        values = list(points.Get())
        values[2] = Gf.Vec3f(0, float("inf"), 0)
        points.Set(values)
    edit(quad_stage, change)
    assert f"quad.usda: <{MESH}>.points[2]: Infinity is not a finite number (allowed: finite numbers)" \
        in errors(quad_stage)


def test_scratch_map_must_be_raw_and_decoded_to_signed_values(quad_stage):
    texture = f"{MATERIAL}/ScratchTexture"

    def change(stage):
        shader = UsdShade.Shader(stage.GetPrimAtPath(texture))
        shader.GetInput("sourceColorSpace").Set("sRGB")
        shader.GetInput("bias").Set(Gf.Vec4f(0, 0, 0, 0))
    edit(quad_stage, change)
    assert errors(quad_stage) == [
        f'quad.usda: <{texture}>.inputs:sourceColorSpace: "sRGB" decodes the scratch map as colour (allowed: "raw"; '
        "spec eq. (18))",
        f"quad.usda: <{texture}>.inputs:bias: (0, 0, 0, 0) does not decode the scratch map to [−1, 1] "
        "(allowed: (-1, -1, -1, 0))"]


def test_texture_file_that_does_not_resolve(quad_stage):
    texture = f"{MATERIAL}/ScratchTexture"
    edit(quad_stage, lambda stage: UsdShade.Shader(stage.GetPrimAtPath(texture)).GetInput("file").Set(
        Sdf.AssetPath("./gone.png")))
    assert f"quad.usda: <{texture}>.inputs:file: @./gone.png@ does not resolve (the file is missing)" \
        in errors(quad_stage)


def test_scratch_map_primvar_must_exist_on_the_mesh(quad_stage):
    edit(quad_stage, lambda stage: UsdShade.Shader(stage.GetPrimAtPath(f"{MATERIAL}/TexCoord0")).GetInput(
        "varname").Set("st3"))
    assert f"quad.usda: <{MESH}>.primvars:st3: missing: the scratch map of <{MATERIAL}> reads it" in errors(quad_stage)


def test_distribution_warnings_and_a_missing_fallback(quad_stage):
    def change(stage):
        node = UsdShade.Shader(stage.GetPrimAtPath(NODE))
        node.CreateInput("distribution", Sdf.ValueTypeNames.Token).Set("ward")
        UsdShade.Material(stage.GetPrimAtPath(MATERIAL)).GetSurfaceOutput().ClearSources()
    edit(quad_stage, change)
    assert errors(quad_stage) == []
    found = warnings(quad_stage)
    assert f'quad.usda: <{NODE}>.inputs:exponents: warning: exponents is ignored with distribution "ward" (it ' \
           'applies to "ashikhmin-shirley" only)' in found
    assert any(f"<{MATERIAL}>.outputs:surface: warning: no UsdPreviewSurface" in w for w in found)


def test_node_input_of_the_wrong_type_is_caught_by_usd_cores_sdr_compliance(quad_stage):
    def change(stage):
        prim = stage.GetPrimAtPath(NODE)
        prim.RemoveProperty("inputs:rotation")
        prim.CreateAttribute("inputs:rotation", Sdf.ValueTypeNames.Double).Set(0.5)
    edit(quad_stage, change)
    assert any(f"<{NODE}>.inputs:rotation" in e and "ShaderSdrCompliance" in e for e in errors(quad_stage))


def test_cli_exit_codes_and_json(quad_stage):
    done = subprocess.run([sys.executable, "-m", "burnish", "validate", str(quad_stage)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    edit(quad_stage, lambda stage: stage.GetPrimAtPath(MESH).RemoveProperty("primvars:bitangentSigns"))
    done = subprocess.run([sys.executable, "-m", "burnish", "validate", "--json", str(quad_stage)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    (problem,) = json.loads(done.stdout)
    assert problem == {"severity": "error", "file": str(quad_stage), "pointer": f"<{MESH}>.primvars:bitangentSigns",
                       "message": f"missing (the material <{MATERIAL}> uses EXT_materials_scratched_anisotropy)"}
