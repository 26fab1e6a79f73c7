"""Tests of the USD binding: schema/usd/shaderDefs.usda as an Sdr node, against CONTRACT.md "USD binding".

usd-core is a dev dependency, so these tests import it directly and fail, not
skip, where it is missing.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from pxr import Gf, Plug, Sdf, Sdr, Usd, UsdShade

from burnish.schema import SDR_SEARCH_PATH, SHADER_DEFS, USD_PLUGIN_INFO
from burnish.tools.usd.registry import (
    NODE_ID,
    PLUGIN_NAME,
    RENDER_CONTEXT,
    SOURCE_TYPE,
    register_shader_node,
    shader_defs_path,
)

T = Sdf.ValueTypeNames
# CONTRACT.md "USD binding": input name -> (USD type, Sdr type, default).
# scratchTexture's default (0, 0, 1) is the flat normal, i.e. Δ = 0 (the contract gives none).
CONTRACT_INPUTS = {
    "distribution": (T.Token, "string", "ashikhmin-shirley"),
    "exponents": (T.Float2, "float", (100.0, 100.0)),
    "wardRoughness": (T.Float2, "float", (0.2, 0.2)),
    "rotation": (T.Float, "float", 0.0),
    "deformation": (T.Token, "string", "smooth"),
    "energyConserving": (T.Bool, "int", False),
    "scratchTexture": (T.Float3, "float", (0.0, 0.0, 1.0)),
    "scratchScale": (T.Float, "float", 1.0),
    "diffuseColor": (T.Color3f, "color", (1.0, 1.0, 1.0)),
    "metallic": (T.Float, "float", 1.0),
    "roughness": (T.Float, "float", 1.0),
    "normal": (T.Normal3f, "normal", (0.0, 0.0, 1.0)),
    "occlusion": (T.Float, "float", 1.0),
    "emissiveColor": (T.Color3f, "color", (0.0, 0.0, 0.0)),
    "anisotropyStrength": (T.Float, "float", 0.0),
    "anisotropyRotation": (T.Float, "float", 0.0),
    # Spec §5.2: KHR anisotropyTexture decoded (2r − 1, 2g − 1, b); unconnected = direction +x, strength 1.
    "anisotropyTexture": (T.Float3, "float", (1.0, 0.0, 1.0)),
}
CONTRACT_OPTIONS = {
    "distribution": ["ashikhmin-shirley", "ward", "ggx"],
    "deformation": ["none", "linear", "smooth"],
}
FLOAT32_DEFAULTS = 1e-7  # defaults are stored as float32: 0.2 reads back as 0.2000000029802


def as_tuple(value):
    if isinstance(value, (Gf.Vec2f, Gf.Vec3f)):
        return tuple(value)
    return value


def test_register_shader_node_is_idempotent():
    node = register_shader_node()
    assert register_shader_node().GetIdentifier() == node.GetIdentifier() == NODE_ID
    same_type = [n for n in Sdr.Registry().GetShaderNodesByIdentifier(NODE_ID)
                 if n.GetSourceType() == SOURCE_TYPE]
    assert len(same_type) == 1
    assert node.GetSourceType() == SOURCE_TYPE
    assert node.GetResolvedDefinitionURI() == str(SHADER_DEFS)


def test_node_inputs_have_the_contract_names_types_and_defaults():
    node = register_shader_node()
    assert sorted(node.GetShaderInputNames()) == sorted(CONTRACT_INPUTS)
    for name, (usd_type, sdr_type, default) in CONTRACT_INPUTS.items():
        prop = node.GetShaderInput(name)
        assert prop.GetTypeAsSdfType().GetSdfType() == usd_type, name
        assert prop.GetType() == sdr_type, name
        assert as_tuple(prop.GetDefaultValueAsSdfType()) == pytest.approx(default, abs=FLOAT32_DEFAULTS) \
            if not isinstance(default, str) else prop.GetDefaultValueAsSdfType() == default, name
    for name, options in CONTRACT_OPTIONS.items():
        assert [value for value, _ in node.GetShaderInput(name).GetOptions()] == options
    for name in ("distribution", "deformation", "energyConserving"):
        assert not node.GetShaderInput(name).IsConnectable(), name  # interfaceOnly parameters
    assert node.GetShaderInput("scratchTexture").IsConnectable()


def test_node_has_one_surface_terminal_output():
    node = register_shader_node()
    assert node.GetShaderOutputNames() == ["surface"]
    output = node.GetShaderOutput("surface")
    assert output.GetTypeAsSdfType().GetSdfType() == T.Token
    assert output.GetMetadata()["renderType"] == "terminal surface"


def test_plug_info_is_a_resource_plugin_naming_the_shader_definitions():
    info = json.loads(USD_PLUGIN_INFO.read_text(encoding="utf-8"))
    (plugin_info,) = info["Plugins"]
    assert plugin_info["Type"] == "resource" and plugin_info["Name"] == PLUGIN_NAME
    assert shader_defs_path() == str(SHADER_DEFS)
    plugin = Plug.Registry().GetPluginWithName(PLUGIN_NAME)
    assert plugin.isResource and plugin.metadata["ShaderDefs"] == [SHADER_DEFS.name]


def test_material_render_context_reaches_the_node_and_the_universal_output_the_fallback():
    node = register_shader_node()
    stage = Usd.Stage.CreateInMemory()
    material = UsdShade.Material.Define(stage, "/Looks/Scratched")
    scratched = UsdShade.Shader.Define(stage, "/Looks/Scratched/ScratchedAnisotropy")
    scratched.SetShaderId(NODE_ID)
    fallback = UsdShade.Shader.Define(stage, "/Looks/Scratched/PreviewSurface")
    fallback.SetShaderId("UsdPreviewSurface")
    material.CreateSurfaceOutput(RENDER_CONTEXT).ConnectToSource(
        scratched.ConnectableAPI(), "surface")
    material.CreateSurfaceOutput().ConnectToSource(fallback.ConnectableAPI(), "surface")
    texture = UsdShade.Shader.Define(stage, "/Looks/Scratched/ScratchMap")
    texture.SetShaderId("UsdUVTexture")
    texture.CreateInput("sourceColorSpace", T.Token).Set("raw")
    texture.CreateInput("scale", T.Float4).Set(Gf.Vec4f(2, 2, 2, 1))
    texture.CreateInput("bias", T.Float4).Set(Gf.Vec4f(-1, -1, -1, 0))
    scratched.CreateInput("scratchTexture", T.Float3).ConnectToSource(
        texture.ConnectableAPI(), "rgb", UsdShade.AttributeType.Output, T.Float3)

    source, _, _ = material.ComputeSurfaceSource(RENDER_CONTEXT)
    assert source.GetPath() == scratched.GetPath()
    source, _, _ = material.ComputeSurfaceSource()
    assert source.GetPath() == fallback.GetPath()
    assert scratched.GetShaderNodeForSourceType(SOURCE_TYPE).GetIdentifier() == node.GetIdentifier()
    connected, _, _ = scratched.GetInput("scratchTexture").GetConnectedSource()
    assert connected.GetPath() == texture.GetPath()


def test_node_is_visible_through_sdr_filesystem_discovery_variables():
    """PXR_SDR_FS_PLUGIN_SEARCH_PATHS + PXR_SDR_FS_PLUGIN_ALLOWED_EXTS=usda find the node, no Python call."""
    probe = (
        "import json\n"
        "from pxr import Sdr\n"
        f"node = Sdr.Registry().GetShaderNodeByIdentifier({NODE_ID!r})\n"
        "print(json.dumps({'valid': bool(node), 'inputs': sorted(node.GetShaderInputNames()) if node else [],"
        " 'sourceType': node.GetSourceType() if node else None}))\n"
    )
    env = {**os.environ, "PXR_SDR_FS_PLUGIN_SEARCH_PATHS": str(SDR_SEARCH_PATH),
           "PXR_SDR_FS_PLUGIN_ALLOWED_EXTS": "usda"}
    done = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result == {"valid": True, "inputs": sorted(CONTRACT_INPUTS), "sourceType": ""}
