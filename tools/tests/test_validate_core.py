"""``burnish validate`` and the loaders agree: a file validate passes is a file every loader loads.

Issue 10's fuzzing run found 3051 inputs that validate passed and the loader refused. Validate
now runs the loader's own code on the document it parsed (tools/validate_core.py). Each case
below is schema-valid glTF that the loader refuses; validate must report that refusal as an
error at the loader's JSON pointer, and `burnish validate` must exit 1 on it. The fuzz target
``validate`` (tools/tests/test_fuzz.py, ``burnish bench fuzz``) checks the same agreement on
mutated samples.
"""

from __future__ import annotations

import copy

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
}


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
