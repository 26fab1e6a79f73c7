"""Hostile file references, glTF and USD alike: refused cleanly, nothing outside the folder opened or copied.

Each test builds a world (:func:`hostile_assets.world`): an asset folder, and beside it a
canary file with a random token and a USD layer whose Mesh carries the token. The asset
names a file it must not read (outside its folder by ``..``, an absolute path, ``%2e%2e``, a
symbolic link; ``/etc/passwd``, ``/proc/self/environ``, ``/dev/zero``; a folder; a FIFO) and
a burnish command runs on it in a subprocess under strace with an address-space limit. The
tests prove, for the command:

- it exits 2 with one ``burnish: error:`` line and no traceback, within the timeout (no hang);
- the token never appears in its output, and strace saw no ``open`` of the refused file;
- it leaves no output behind (no converted file, no ``*_textures/`` folder);
- with ``burnish --allow-dir`` naming the folder, the same reference is followed (the rule
  is the folder, not the spelling).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from . import hostile_assets as h

GLTF_ESCAPES = {
    "dotdot": "../canary.bin",
    "percent-dotdot": "%2e%2e/canary.bin",
    "absolute": "{root}/canary.bin",
    "symlink": "link.bin",
    "etc-passwd": "/etc/passwd",
    "proc-environ": "/proc/self/environ",
    "dev-zero": "/dev/zero",
    "folder": "sub",
    "fifo": "pipe.bin",
}
USD_TEXTURE_ESCAPES = {
    "dotdot": "../canary.png",
    "absolute": "{root}/canary.png",
    "symlink": "link.png",
    "etc-passwd": "/etc/passwd",
    "proc-environ": "/proc/self/environ",
    "dev-zero": "/dev/zero",
    "folder": "sub",
    "fifo": "pipe.png",
}


def _furnish(world: h.World) -> None:
    """The asset folder's traps: a link to the canary, a folder, a FIFO (opening it would block)."""
    (world.asset / "link.bin").symlink_to(world.root / "canary.bin")
    (world.asset / "link.png").symlink_to(world.root / "canary.png")
    (world.asset / "sub").mkdir()
    os.mkfifo(world.asset / "pipe.bin")
    os.mkfifo(world.asset / "pipe.png")


def _refused_cleanly(run: h.Run, world: h.World, *, forbidden: list[str]) -> None:
    assert run.returncode == 2, run.output
    assert "Traceback" not in run.output, run.output
    assert "burnish: error:" in run.output, run.output
    assert world.token not in run.output, "the refusal quotes the refused file's contents"
    for path in forbidden:
        assert not any(opened == path or opened.endswith("/" + os.path.basename(path)) and
                       Path(opened).resolve() == Path(path).resolve() for opened in run.opened), \
            f"{path} was opened: {[o for o in run.opened if os.path.basename(path) in o]}"


def _outputs(world: h.World) -> list[str]:
    return sorted(p.relative_to(world.asset).as_posix() for p in world.asset.rglob("*")
                  if p.relative_to(world.asset).parts[0] == "out" and p != world.out)


def _forbidden(world: h.World, target: str) -> list[str]:
    if target.startswith(("/etc", "/proc", "/dev")):
        return [target]
    return [str(world.root / name) for name in ("canary.bin", "canary.png", "canary.txt", "outside.usda")]


# ================================================================= glTF


@pytest.mark.parametrize("slot", ["buffer", "image"])
@pytest.mark.parametrize("name", sorted(GLTF_ESCAPES))
def test_gltf_reference_outside_the_folder_is_refused_by_validate_and_convert(tmp_path, name, slot):
    """A glTF buffer or image URI of each escape: validate and convert exit 2, open nothing outside, write nothing."""
    world = h.world(tmp_path)
    _furnish(world)
    uri = GLTF_ESCAPES[name].format(root=world.root)
    if slot == "buffer":
        document = h.gltf_triangle(buffer_uri=uri)
    else:
        document = h.gltf_triangle(image_uri=uri)
    asset = h.write_gltf(world.asset, document, bin_data=h.triangle_bin())
    for number, command in enumerate((["validate", str(asset)],
                                      ["convert", str(asset), str(world.out / "scene.usda")])):
        run = h.run_cli(*command, cwd=world.asset, trace=tmp_path / f"trace{number}.txt")
        if command[0] == "validate":   # validate reports errors with exit 1, one line each
            assert run.returncode == 1 and "Traceback" not in run.output and world.token not in run.output, run.output
        else:
            _refused_cleanly(run, world, forbidden=_forbidden(world, uri))
        assert not any(Path(p).name.startswith("canary") for p in run.opened), run.opened
    assert _outputs(world) == []


def test_gltf_buffer_outside_is_read_when_the_folder_is_allowed(tmp_path):
    """The same ``../`` buffer loads once ``--allow-dir`` names its folder: the rule is where the file lies."""
    world = h.world(tmp_path)
    (world.root / "shared").mkdir()
    (world.root / "shared" / "tri.bin").write_bytes(h.triangle_bin())
    asset = h.write_gltf(world.asset, h.gltf_triangle(buffer_uri="../shared/tri.bin"))
    refused = h.run_cli("validate", str(asset), cwd=world.asset, trace=tmp_path / "t0.txt")
    assert refused.returncode == 1 and "outside" in refused.output, refused.output
    allowed = h.run_cli("--allow-dir", str(world.root / "shared"), "convert", str(asset), str(world.out / "x.usda"),
                        cwd=world.asset, trace=tmp_path / "t1.txt")
    assert allowed.returncode == 0, allowed.output
    assert (world.out / "x.usda").is_file()


# =================================================================== USD


@pytest.mark.parametrize("name", sorted(USD_TEXTURE_ESCAPES))
def test_usd_texture_outside_the_folder_is_refused_by_render_inputs(tmp_path, name):
    """A UsdUVTexture file of each escape: ``convert X.usda Y.gltf`` exits 2, reads nothing outside, copies nothing."""
    world = h.world(tmp_path)
    _furnish(world)
    texture = USD_TEXTURE_ESCAPES[name].format(root=world.root)
    stage = world.asset / "scene.usda"
    stage.write_text(h.usda_stage(texture))
    run = h.run_cli("convert", str(stage), str(world.out / "scene.gltf"), cwd=world.asset, trace=tmp_path / "t.txt")
    _refused_cleanly(run, world, forbidden=_forbidden(world, texture))
    assert _outputs(world) == [], "no glTF, no .bin, no scene_textures/ folder"
    assert f"@{texture}@" in run.output, "the refusal names the asset path as authored"


def test_usd_texture_refusal_reaches_the_loader_and_validate(tmp_path):
    """The loader (load_any, used by render and reference render) and validate refuse the same texture."""
    from burnish.scene.errors import SceneError
    from burnish.scene.loading import load_any
    from burnish.tools.usd.validate import validate_stage

    world = h.world(tmp_path)
    stage = world.asset / "scene.usda"
    stage.write_text(h.usda_stage("../canary.png"))
    with pytest.raises(SceneError, match=r"texture @\.\./canary\.png@ resolves outside the asset's folder"):
        load_any(stage)
    errors = [d for d in validate_stage(stage) if d.severity == "error"]
    assert any("outside the asset's folder" in d.message for d in errors), errors
    assert world.token not in " ".join(d.message for d in errors)


ARCS = {
    "sublayer": dict(layer_metadata="subLayers = [@../outside.usda@]"),
    "reference": dict(extra='def "Ref" (references = @../outside.usda@) {}'),
    "payload": dict(extra='def "Pay" (payload = @../outside.usda@) {}'),
    "variant-reference": dict(world_metadata='variants = { string v = "a" }\n    prepend variantSets = "v"',
                              extra='variantSet "v" = { "a" { def "InVariant" (references = @../outside.usda@) {} } }'),
    "absolute-reference": dict(extra='def "Ref" (references = @{root}/outside.usda@) {}'),
    "expression": dict(extra='def "Ref" (references = @`"../outside.usda"`@) {}'),
    "clip": dict(extra='def Xform "Clipped" (clips = { dictionary default = { asset[] assetPaths = [@../outside.usda@]\n'
                       '    asset manifestAssetPath = @../outside.usda@ } }) {}'),
}


@pytest.mark.parametrize("arc", sorted(ARCS))
def test_usd_composition_arc_to_an_outside_layer_is_never_opened(tmp_path, arc):
    """Sublayer, reference, payload (also inside a variant), value clip, expression: refused before USD opens the layer.

    The outside layer holds a Mesh, so following the arc would draw it and copy it into the
    glTF; strace shows the process never opens the file.
    """
    world = h.world(tmp_path)
    parts = {key: value.replace("{root}", str(world.root)) for key, value in ARCS[arc].items()}
    (world.asset / "tex.png").write_bytes(h.png(2, 2))
    stage = world.asset / "scene.usda"
    stage.write_text(h.usda_stage("tex.png", **parts))
    for number, command in enumerate((["convert", str(stage), str(world.out / "scene.gltf")],
                                      ["validate", str(stage)])):
        run = h.run_cli(*command, cwd=world.asset, trace=tmp_path / f"t{number}.txt")
        if command[0] == "validate":
            assert run.returncode == 1 and "Traceback" not in run.output, run.output
            assert world.token not in run.output
            assert str(world.root / "outside.usda") not in run.opened
        else:
            _refused_cleanly(run, world, forbidden=[str(world.root / "outside.usda")])
    assert _outputs(world) == []


def test_usd_reference_inside_the_folder_still_composes(tmp_path):
    """A reference to a layer inside the folder is followed (the check does not refuse every arc)."""
    from burnish.scene.usd import load

    world = h.world(tmp_path)
    (world.asset / "tex.png").write_bytes(h.png(2, 2))
    (world.asset / "inner.usda").write_text(h.usda_mesh_layer("inside"))
    stage = world.asset / "scene.usda"
    stage.write_text(h.usda_stage("tex.png", extra='def "Ref" (references = @./inner.usda@) {}'))
    scene = load(stage)
    assert {instance.node for instance in scene.instances} == {"/World/Tri", "/World/Ref/LeakMesh"}


def test_usd_outside_texture_is_read_when_the_folder_is_allowed(tmp_path):
    """With ``--allow-dir`` naming the canary's folder, the texture is followed and converted (copied beside the glTF)."""
    world = h.world(tmp_path)
    (world.root / "shared").mkdir()
    (world.root / "shared" / "t.png").write_bytes(h.png(2, 2))
    stage = world.asset / "scene.usda"
    stage.write_text(h.usda_stage("../shared/t.png"))
    run = h.run_cli("--allow-dir", str(world.root / "shared"), "convert", str(stage), str(world.out / "s.gltf"),
                    cwd=world.asset, trace=tmp_path / "t.txt")
    assert run.returncode == 0, run.output
    assert (world.out / "s_textures" / "t.png").read_bytes() == (world.root / "shared" / "t.png").read_bytes()


@pytest.mark.parametrize("where", ["layer", "shader"])
def test_usd_bad_custom_data_json_is_a_clean_error(tmp_path, where):
    """customData glTF JSON that does not parse: a one-line error naming it, no JSONDecodeError, nothing written."""
    world = h.world(tmp_path)
    (world.asset / "tex.png").write_bytes(h.png(2, 2))
    stage = world.asset / "scene.usda"
    if where == "layer":
        stage.write_text(h.usda_stage("tex.png", layer_metadata='customLayerData = { string "gltf:json" = "{not json" }'))
    else:
        text = h.usda_stage("tex.png").replace('def Shader "Tex"\n', 'def Shader "Tex" (\n'
                                                '            customData = { dictionary gltf = { string json = "[1, 2" } }\n        )\n')
        stage.write_text(text)
    run = h.run_cli("convert", str(stage), str(world.out / "s.gltf"), cwd=world.asset, trace=tmp_path / "t.txt")
    _refused_cleanly(run, world, forbidden=[])
    assert "gltf:json" in run.output and "not valid JSON" in run.output, run.output
    assert _outputs(world) == []
