"""``burnish validate`` and the loaders agree: a file validate passes is a file every loader loads.

Issue 10's fuzzing run found 3051 inputs that validate passed and the loader refused. Validate
now runs the loader's own code on the document it parsed (tools/validate_core.py). Each case
below is schema-valid glTF that the loader refuses; validate must report that refusal as an
error at the loader's JSON pointer, and `burnish validate` must exit 1 on it. The fuzz target
``validate`` (tools/tests/test_fuzz.py, ``burnish bench fuzz``) checks the same agreement on
mutated samples.
"""

from __future__ import annotations

import base64
import copy
from pathlib import Path

import pytest

from burnish.scene.errors import SceneError
from burnish.scene.gltf import load
from burnish.tools.validate.check import validate_path
from burnish.tools.validate.report import ERROR

from . import hostile_assets as h


CASES = {
    # name: (edit of the clean triangle, pointer the loader names)
    "accessor-past-its-view": (lambda d: d["accessors"][0].update(count=4), "/accessors/0"),
    "buffer-length-lie": (lambda d: d["buffers"][0].update(byteLength=4096), "/buffers/0/byteLength"),
    "view-past-its-buffer": (lambda d: d["bufferViews"][1].update(byteOffset=60), "/bufferViews/1"),
    "index-out-of-range": (lambda d: (d["accessors"].append({"bufferView": 2, "componentType": 5123, "count": 3,
                                                             "type": "SCALAR"}),
                                      d["bufferViews"].append({"buffer": 1, "byteLength": 6}),
                                      d["buffers"].append({"uri": "data:application/octet-stream;base64,AAABAAcA",
                                                           "byteLength": 6}),
                                      d["meshes"][0]["primitives"][0].update(indices=2)),
                           "/meshes/0/primitives/0/indices"),
    "dangling-mesh": (lambda d: d["nodes"][0].update(mesh=5), "/nodes/0/mesh"),
    "dangling-material": (lambda d: d["meshes"][0]["primitives"][0].update(material=3),
                          "/meshes/0/primitives/0/material"),
    "dangling-child": (lambda d: d["nodes"][0].update(children=[9]), "/nodes/0/children/0"),
    # 0 → 1 → 0: the root is its own grandchild, so the loader refuses it as a root.
    "node-cycle": (lambda d: (d["nodes"].append({"children": [0]}), d["nodes"][0].update(children=[1])),
                   "/scenes/0/nodes/0"),
    "zero-fov": (lambda d: (d.update(cameras=[{"type": "perspective", "perspective": {"yfov": 0, "znear": 0.1}}]),
                            d["nodes"][0].update(camera=0)), "/cameras/0/perspective/yfov"),
    "negative-intensity": (lambda d: (d.update(extensionsUsed=["KHR_lights_punctual"],
                                               extensions={"KHR_lights_punctual": {"lights": [
                                                   {"type": "point", "intensity": -1}]}}),
                                      d["nodes"][0].update(extensions={"KHR_lights_punctual": {"light": 0}})),
                           "/extensions/KHR_lights_punctual/lights/0/intensity"),
    "non-affine-matrix": (lambda d: d["nodes"][0].update(matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2]),
                          "/nodes/0/matrix"),
    "zero-quaternion": (lambda d: d["nodes"][0].update(rotation=[0, 0, 0, 0]), "/nodes/0/rotation"),
    "corrupt-image": (lambda d: d.update(images=[{"uri": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUg=="}],
                                         textures=[{"source": 0}],
                                         materials=[{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]),
                      "/images/0"),
    # Spec §4.8's numeric rules (burnish.scene.limits), which the renderers need: each passed
    # validate once and then raised in a renderer or gave NaN pixels (issue 10).
    "camera-scale-0": (lambda d: _camera_node(d, scale=[0, 0, 0]), "/nodes/1"),
    "camera-scale-1e-300": (lambda d: _camera_node(d, scale=[1e-300, 1, 1]), "/nodes/1"),
    "light-scale-0": (lambda d: _light_node(d, {"type": "directional"}, scale=[0, 1, 1]), "/nodes/1"),
    "light-intensity-1e38": (lambda d: _light_node(d, {"type": "point", "intensity": 1e38}),
                             "/extensions/KHR_lights_punctual/lights/0/intensity"),
    "spot-cones-crossed": (lambda d: _light_node(d, {"type": "spot", "spot": {"innerConeAngle": 0.5,
                                                                               "outerConeAngle": 0.4}}),
                           "/extensions/KHR_lights_punctual/lights/0/spot/innerConeAngle"),
    "translation-1e13": (lambda d: d["nodes"][0].update(translation=[1e13, 0, 0]), "/nodes/0"),
    # 1e7 on each of two nodes is allowed alone; their product 1e14 is not.
    "scales-multiply-past-1e12": (lambda d: (d["nodes"][0].update(scale=[1e7] * 3),
                                             d["nodes"].append({"scale": [1e7] * 3, "children": [0]}),
                                             d["scenes"][0].update(nodes=[1])), "/nodes/0"),
    # The reference renderer raised on this one; the GL viewer sampled texel (0, 0).
    "texcoord-set-missing": (lambda d: _textured(d, texCoord=1), "/meshes/0/primitives/0"),
}


def _camera_node(document: dict, **node) -> None:
    document["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}]
    document["nodes"].append({"camera": 0, **node})
    document["scenes"][0]["nodes"].append(len(document["nodes"]) - 1)


def _light_node(document: dict, light: dict, **node) -> None:
    document.update(extensionsUsed=["KHR_lights_punctual"], extensions={"KHR_lights_punctual": {"lights": [light]}})
    document["nodes"].append({"extensions": {"KHR_lights_punctual": {"light": 0}}, **node})
    document["scenes"][0]["nodes"].append(len(document["nodes"]) - 1)


def _textured(document: dict, **texture_info) -> None:
    document.update(images=[{"uri": "data:image/png;base64," + base64.b64encode(h.png(2, 2)).decode()}],
                    textures=[{"source": 0}],
                    materials=[{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, **texture_info}}}])
    document["meshes"][0]["primitives"][0]["material"] = 0


@pytest.mark.parametrize("name", sorted(CASES))
def test_validate_reports_what_the_loader_refuses(tmp_path, name):
    """Schema-valid glTF the loader refuses: validate has an error at the loader's pointer (it said 0 errors before)."""
    edit, pointer = CASES[name]
    document = copy.deepcopy(h.gltf_triangle())
    edit(document)
    path = h.write_gltf(tmp_path, document, bin_data=h.triangle_bin())
    with pytest.raises(SceneError) as refusal:
        load(path)
    errors = [d for d in validate_path(path) if d.severity == ERROR]
    assert errors, f"validate passes what the loader refuses: {refusal.value}"
    assert errors[-1].pointer.startswith(pointer), (errors[-1].format(), str(refusal.value))


def test_validate_passes_the_clean_triangle(tmp_path):
    """The unedited triangle: the loader loads it and validate reports no error (the check can pass)."""
    path = h.write_gltf(tmp_path, h.gltf_triangle(), bin_data=h.triangle_bin())
    assert len(load(path).instances) == 1
    assert [d for d in validate_path(path) if d.severity == ERROR] == []


# USD stages the USD loader refuses. Cameras and lights go through the glTF loader's own camera
# and light code (burnish.scene.usd StageReader.as_gltf), so the rules are the glTF ones.
_SCALE_ORDER = 'uniform token[] xformOpOrder = ["xformOp:scale"]'
USD_CASES = {
    # name: (prim added under /World, words the refusal must contain)
    "camera-scale-0": ('def Camera "Cam"\n{\n double3 xformOp:scale = (0, 0, 0)\n ' + _SCALE_ORDER + '\n}',
                       "non-zero scale"),
    "camera-focal-length-0": ('def Camera "Cam"\n{\n float focalLength = 0\n}', ".focalLength: 0 is not above 0"),
    "camera-aperture-negative": ('def Camera "Cam"\n{\n float verticalAperture = -3\n}', ".verticalAperture"),
    "camera-clipping-reversed": ('def Camera "Cam"\n{\n float2 clippingRange = (5, 1)\n}',
                                 "zfar: 1 is not above znear 5"),
    "light-intensity-1e38": ('def SphereLight "Light"\n{\n float inputs:intensity = 1e38\n}', "intensity"),
    "light-scale-0": ('def DistantLight "Light"\n{\n double3 xformOp:scale = (0, 1, 1)\n ' + _SCALE_ORDER + '\n}',
                      "non-zero scale"),
    "light-colour-negative": ('def SphereLight "Light"\n{\n color3f inputs:color = (-1, 1, 1)\n}', "color/0"),
    "spot-cone-negative": ('def SphereLight "Light" (\n prepend apiSchemas = ["ShapingAPI"]\n)\n{\n'
                           ' float inputs:shaping:cone:angle = -5\n}', "spot/"),
}


@pytest.mark.parametrize("name", sorted(USD_CASES))
def test_validate_reports_what_the_usd_loader_refuses(tmp_path, name):
    """A USD camera or light the loader refuses: validate has an error naming the same rule (it passed, or
    the loader raised ZeroDivisionError, before)."""
    from burnish.scene.usd import load as load_usd
    from burnish.tools.usd.validate import validate_stage

    prim, words = USD_CASES[name]
    (tmp_path / "tex.png").write_bytes(h.png(2, 2))
    path = tmp_path / "stage.usda"
    path.write_text(h.usda_stage(extra=prim))
    with pytest.raises(SceneError) as refusal:
        load_usd(path)
    assert words in str(refusal.value)
    errors = [d for d in validate_stage(path) if d.severity == ERROR]
    assert errors and words in errors[-1].message, ([d.format() for d in errors], str(refusal.value))


def test_validate_passes_a_usd_stage_with_a_camera_and_a_spot_light(tmp_path):
    """The same stage with a sound camera and spot light: both load and validate finds no error (the checks can pass)."""
    from burnish.scene.usd import load as load_usd
    from burnish.tools.usd.validate import validate_stage

    (tmp_path / "tex.png").write_bytes(h.png(2, 2))
    path = tmp_path / "stage.usda"
    path.write_text(h.usda_stage(extra='def Camera "Cam"\n{\n}\ndef SphereLight "Light" (\n prepend apiSchemas = '
                                       '["ShapingAPI"]\n)\n{\n float inputs:shaping:cone:angle = 30\n}'))
    scene = load_usd(path)
    assert len(scene.cameras) == 1 and [light.type for light in scene.lights] == ["spot"]
    assert [d.format() for d in validate_stage(path) if d.severity == ERROR] == []


def test_usd_validate_opens_the_stage_and_checks_each_extension_node_once(monkeypatch):
    """samples/usd/fig12 (three materials with the extension's node): `burnish validate` runs the schema on it
    once and opens the stage once, though the loader runs too (before: twice each, issue 10)."""
    from burnish.scene import usd as usd_loader
    from burnish.scene.usd import confine as usd_confine
    from burnish.tools.usd import validate as usd_validate
    from burnish.tools.validate import schema

    schema_runs, opens = [], []
    check, open_confined = schema.validate_extension_object, usd_confine.open_confined_stage
    for module in (usd_validate, schema):   # the validator's name and the one the loader imports
        monkeypatch.setattr(module, "validate_extension_object",
                            lambda *a, **k: schema_runs.append(1) or check(*a, **k))
    monkeypatch.setattr(usd_confine, "open_confined_stage", lambda *a, **k: opens.append(1) or open_confined(*a, **k))
    sample = Path(__file__).resolve().parents[2] / "samples" / "usd" / "fig12-scratched-plate-point-light.usdc"
    reader = usd_loader.StageReader(sample)
    nodes = [material for material in reader.material_prims() if usd_validate.node_of(material) is not None]
    opens.clear()
    assert [d.format() for d in usd_validate.validate_stage(sample) if d.severity == ERROR] == []
    assert len(nodes) == 3 and len(schema_runs) == len(nodes), (len(nodes), len(schema_runs))
    assert len(opens) == 1
