"""Hostile numbers, hostile depth, partial output and small CLI defects (issue 10, items 3, 5, 8).

Each hostile asset is the renderer tests' scratched quad (viewer/tests/gltf_builder.py: a
screen-filling quad with a 16-bit scratch map, a camera, a directional light) with one value
made hostile. Everything runs through ``burnish.cli.main``, the entry point a user's command
line runs, so an uncaught exception (a traceback for the user) fails the test. What is proved:

- refused assets: exit 2, one line naming the file and the JSON pointer, no output file;
- assets that load: both renderers (GL viewer and CPU reference, 16×16) write only finite pixels;
- a failing writer leaves nothing behind (output folder and ``textures/`` included).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from burnish.cli import main
from burnish.viewer.tests.gltf_builder import EXTENSION, scratched_quad

SIZE = ["--size", "16", "16"]     # tiny: these tests prove robustness, not appearance
LIGHTS = "KHR_lights_punctual"


def hostile(folder: Path, edit, name: str = "hostile") -> Path:
    """The scratched quad written to ``folder/NAME.gltf`` after ``edit(document)``; ``edit`` may
    return replacement JSON text instead (for what json.dumps cannot write)."""
    path = scratched_quad(folder, name=name)
    document = json.loads(path.read_text())
    text = edit(document)
    path.write_text(text if isinstance(text, str) else json.dumps(document))
    return path


def outputs(folder: Path, asset: Path) -> set[str]:
    """Files and folders in ``folder`` other than the asset's own (asset, .bin, scratch map)."""
    own = {asset.name, asset.with_suffix(".bin").name, f"{asset.stem}-scratch.png"}
    return {p.name for p in folder.iterdir()} - own


def refused_everywhere(tmp_path, capsys, asset: Path, pointer: str, words: str) -> None:
    """validate reports it; render, reference render and convert exit 2 with one line naming
    FILE: POINTER and write nothing."""
    commands = {"render": ["render", str(asset), "-o", str(tmp_path / "gl.exr"), *SIZE],
                "reference": ["reference", "render", str(asset), "-o", str(tmp_path / "ref.exr"), *SIZE,
                              "--workers", "1"],
                "convert": ["convert", str(asset), str(tmp_path / "out" / "twin.usda")]}
    for label, argv in commands.items():
        assert main(argv) == 2, label
        error = capsys.readouterr().err.strip()
        assert error.count("\n") == 0 and f"{asset}: {pointer}" in error and words in error, (label, error)
    assert outputs(tmp_path, asset) == set(), "nothing written, no output folder made"


def renders_finite(tmp_path, capsys, asset: Path) -> None:
    """Both renderers draw the asset at 16×16 with only finite pixels, and convert succeeds."""
    from burnish.conformance.reference.output import read_exr as read_reference
    from burnish.viewer.output import read_exr

    assert main(["render", str(asset), "-o", str(tmp_path / "gl.exr"), *SIZE]) == 0
    assert main(["reference", "render", str(asset), "-o", str(tmp_path / "ref.exr"), *SIZE, "--workers", "1"]) == 0
    assert main(["convert", str(asset), str(tmp_path / "usd" / "twin.usda")]) == 0
    capsys.readouterr()
    gl, reference = read_exr(tmp_path / "gl.exr"), read_reference(tmp_path / "ref.exr")
    assert gl.shape[:2] == reference.shape[:2] == (16, 16)
    assert np.isfinite(gl).all() and np.isfinite(reference).all()
    assert gl[..., :3].max() > 0 and reference.max() > 0, "the quad is lit in both: the check sees pixels"


# ----------------------------------------------------------------- JSON numbers and nesting


def test_integer_of_401_digits_is_refused_with_its_pointer(tmp_path, capsys):
    def edit(document):
        return json.dumps(document).replace('"intensity": 3.0', '"intensity": ' + "9" * 401)

    asset = hostile(tmp_path, edit)
    assert main(["validate", str(asset)]) == 1
    assert f"/extensions/{LIGHTS}/lights/0/intensity: 99999999999999999999… (401 characters) overflows" \
        in capsys.readouterr().out
    refused_everywhere(tmp_path, capsys, asset, f"/extensions/{LIGHTS}/lights/0/intensity", "overflows")


@pytest.mark.parametrize("where", ["name", "extras"])
def test_json_nested_980_deep_is_refused_before_parsing(tmp_path, capsys, where):
    """980 levels: json.loads survives it, the message quoting it (json.dumps) and jsonschema did not."""
    def edit(document):
        document["materials"][0][where] = "DEEP"
        return json.dumps(document).replace('"DEEP"', "[" * 980 + "]" * 980)

    asset = hostile(tmp_path, edit)
    assert main(["validate", str(asset)]) == 1
    assert "nest more than 128 deep" in capsys.readouterr().out
    for argv in (["render", str(asset), "-o", str(tmp_path / "x.exr"), *SIZE],
                 ["convert", str(asset), str(tmp_path / "x.usda")]):
        assert main(argv) == 2
        error = capsys.readouterr().err
        assert f"{asset}: invalid JSON: character" in error and "nest more than 128 deep" in error
    assert outputs(tmp_path, asset) == set()


def test_json_nested_100_deep_in_extras_still_loads(tmp_path, capsys):
    """The depth limit discriminates: 100 levels (under 128) of extras are fine."""
    def edit(document):
        document["extras"] = "DEEP"
        return json.dumps(document).replace('"DEEP"', "[" * 100 + "]" * 100)

    assert main(["validate", str(hostile(tmp_path, edit))]) == 0


# ------------------------------------------------------------- products that overflow or vanish


@pytest.mark.parametrize("node, scale, pointer, words", [
    (1, [0.0, 0.0, 0.0], "/nodes/1", "a camera node needs a non-zero scale"),        # reference: ValueError
    (2, [0.0, 0.0, 0.0], "/nodes/2", "a light node needs a non-zero scale"),         # NaN direction
    (2, [1e-300, 1e-300, 1e-300], "/nodes/2", "a light node needs a non-zero scale"),  # |d|² underflows
], ids=["camera-scale-0", "light-scale-0", "light-scale-1e-300"])
def test_node_without_a_frame_is_refused(tmp_path, capsys, node, scale, pointer, words):
    asset = hostile(tmp_path, lambda d: d["nodes"][node].update(scale=scale))
    refused_everywhere(tmp_path, capsys, asset, pointer, words)


def test_node_scales_whose_product_overflows_are_refused(tmp_path, capsys):
    """1e200 · 1e200 = inf in float64: the quad under two such nodes."""
    def edit(document):
        document["nodes"][0]["scale"] = [1e200] * 3
        document["nodes"].append({"name": "huge", "scale": [1e200] * 3, "children": [0]})
        document["scenes"][0]["nodes"] = [3, 1, 2]

    asset = hostile(tmp_path, edit)
    refused_everywhere(tmp_path, capsys, asset, "/nodes", "its world transform")


def test_vertices_placed_beyond_1e12_m_are_refused(tmp_path, capsys):
    asset = hostile(tmp_path, lambda d: d["nodes"][0].update(scale=[1e12] * 3, translation=[0, 0, -1e11]))
    refused_everywhere(tmp_path, capsys, asset, "/nodes/0", "reach")


@pytest.mark.parametrize("scale", [[0.0, 0.0, 0.0], [1.0, 1e-300, 1.0]], ids=["zero", "1e-300"])
def test_mesh_node_with_zero_scale_is_not_drawn_and_renders_finite(tmp_path, capsys, scale):
    """A zero scale is how assets hide a node: a warning, not an error; nothing NaN is drawn."""
    asset = hostile(tmp_path, lambda d: d["nodes"][0].update(scale=scale))
    assert main(["render", str(asset), "-o", str(tmp_path / "gl.exr"), *SIZE]) == 0
    assert "/nodes/0: its world transform has a zero (or below 1e-9) scale" in capsys.readouterr().err
    assert main(["reference", "render", str(asset), "-o", str(tmp_path / "ref.exr"), *SIZE, "--workers", "1"]) == 0
    from burnish.conformance.reference.output import read_exr as read_reference
    from burnish.viewer.output import read_exr

    assert np.isfinite(read_exr(tmp_path / "gl.exr")).all() and np.isfinite(read_reference(tmp_path / "ref.exr")).all()


@pytest.mark.parametrize("pointer, edit", [
    (f"/extensions/{LIGHTS}/lights/0/intensity",
     lambda d: d["extensions"][LIGHTS]["lights"][0].update(intensity=1e38)),
    ("/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength",
     lambda d: (d["materials"][0].update(emissiveFactor=[1, 1, 1]),
                d["materials"][0]["extensions"].update(KHR_materials_emissive_strength={"emissiveStrength": 1e38}),
                d["extensionsUsed"].append("KHR_materials_emissive_strength"))),
], ids=["light-intensity-1e38", "emissive-strength-1e38"])
def test_intensities_near_float32_max_are_refused(tmp_path, capsys, pointer, edit):
    asset = hostile(tmp_path, edit)
    refused_everywhere(tmp_path, capsys, asset, pointer, "is above 10000000000")


@pytest.mark.parametrize("rotation", [1e39, 2.0 ** 64, -3.0e300], ids=["1e39", "2^64", "-3e300"])
def test_huge_extension_rotation_renders_finite_in_both_renderers_and_converts(tmp_path, capsys, rotation):
    """float32(1e39) = inf: the loaders reduce the angle mod 2π in float64 first."""
    def edit(document):
        text = json.dumps(document)
        literal = str(2 ** 64) if rotation == 2.0 ** 64 else repr(rotation)   # 2^64 as a JSON integer
        return text.replace('"exponents": [400, 50]', f'"exponents": [400, 50], "rotation": {literal}')

    renders_finite(tmp_path, capsys, hostile(tmp_path, edit))


def test_huge_texture_transform_rotation_renders_finite(tmp_path, capsys):
    def edit(document):
        info = document["materials"][0]["extensions"][EXTENSION]["scratchTexture"]
        info["extensions"] = {"KHR_texture_transform": {"rotation": 1e39}}
        document["extensionsUsed"].append("KHR_texture_transform")

    renders_finite(tmp_path, capsys, hostile(tmp_path, edit))


def test_reduced_rotation_has_the_same_sine_and_cosine():
    from burnish.scene.limits import reduce_angle

    for angle in (0.3, -2.9, 7.0, 1e6, 1e39, 2.0 ** 64):
        reduced = reduce_angle(angle)
        assert -np.pi <= reduced <= np.pi
        if abs(angle) < 1e7:    # beyond, float64 sin itself reduces with its own π
            assert np.isclose(np.sin(reduced), np.sin(angle), atol=1e-9)
            assert np.isclose(np.cos(reduced), np.cos(angle), atol=1e-9)
    assert reduce_angle(0.3) == 0.3, "angles in range are kept exactly"


# ------------------------------------------------------------------------ depth and names


def test_node_chain_1000_deep_loads_renders_and_converts_both_ways(tmp_path, capsys):
    """No recursion on asset-controlled depth: loader, both renderers, glTF → USD → glTF."""
    def edit(document):
        start = len(document["nodes"])
        chain = [{"name": f"link{i}", "children": [start + i + 1]} for i in range(999)] + [{"name": "end"}]
        chain[-1]["children"] = [0]
        document["nodes"] += chain
        document["scenes"][0]["nodes"] = [start, 1, 2]

    asset = hostile(tmp_path, edit)
    renders_finite(tmp_path, capsys, asset)
    assert main(["convert", str(tmp_path / "usd" / "twin.usda"), str(tmp_path / "back.gltf")]) == 0
    back = json.loads((tmp_path / "back.gltf").read_text())
    assert len(back["nodes"]) >= 1000


def test_non_string_node_and_material_names_convert(tmp_path, capsys):
    """A name of 5 or [] went to Tf.MakeValidIdentifier (Boost.Python.ArgumentError)."""
    def edit(document):
        document["nodes"][0]["name"] = 5
        document["materials"][0]["name"] = []

    asset = hostile(tmp_path, edit)
    assert main(["convert", str(asset), str(tmp_path / "twin.usda")]) == 0
    capsys.readouterr()
    text = (tmp_path / "twin.usda").read_text()
    assert "Node_0" in text and "Material_0" in text


# ------------------------------------------------------------------------- no partial output


def test_failed_conversion_leaves_no_textures_folder_and_no_layer(tmp_path, capsys, monkeypatch):
    """A failure after the images were copied (here: while writing the nodes) removes them, the
    textures folder and the output folder the command made."""
    from burnish.tools.usd import from_gltf as usd_convert_from_gltf

    (tmp_path / "in").mkdir()
    asset = scratched_quad(tmp_path / "in")
    def fail(*args, **kwargs):
        raise usd_convert_from_gltf.UsageError("planted failure after the textures were written")
    monkeypatch.setattr(usd_convert_from_gltf.UsdWriter, "_nodes", fail)
    assert main(["convert", str(asset), str(tmp_path / "new" / "deeper" / "quad.usda")]) == 2
    assert "planted failure" in capsys.readouterr().err
    assert not (tmp_path / "new").exists(), "output folders made by convert are removed again"
    existing = tmp_path / "existing"
    existing.mkdir()
    assert main(["convert", str(asset), str(existing / "quad.usda")]) == 2
    assert list(existing.iterdir()) == [], "no quad.usda, no textures copied, no temporary files"


def test_successful_conversion_copies_the_textures_and_creates_the_output_folder(tmp_path, capsys):
    """The same conversion without the planted failure: the folder and the image are made
    (the previous test's check is not vacuous)."""
    (tmp_path / "in").mkdir()
    asset = scratched_quad(tmp_path / "in")
    assert main(["convert", str(asset), str(tmp_path / "new" / "deeper" / "quad.usda")]) == 0
    made = {p.relative_to(tmp_path / "new" / "deeper").as_posix() for p in (tmp_path / "new").rglob("*") if p.is_file()}
    assert made == {"quad.usda", "quad-scratch.png"}


def test_failed_reference_render_leaves_no_files(tmp_path, capsys, monkeypatch):
    """The radiance EXR, coverage PNG and metadata are written, then the preview fails: all go."""
    from burnish.conformance.reference import output

    asset = scratched_quad(tmp_path)
    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device (planted)")
    monkeypatch.setattr(output, "write_preview", fail)
    with pytest.raises(OSError, match="planted"):
        main(["reference", "render", str(asset), "-o", str(tmp_path / "out" / "ref.exr"), *SIZE,
              "--workers", "1", "--preview", str(tmp_path / "out" / "ref.png")])
    assert not (tmp_path / "out").exists()


def test_failed_render_write_removes_the_folder_it_made(tmp_path, capsys, monkeypatch):
    from burnish.viewer import output

    asset = scratched_quad(tmp_path)
    def fail(*args, **kwargs):
        raise output.UsageError("planted: cannot write image")
    monkeypatch.setattr(output, "write_exr", fail)
    assert main(["render", str(asset), "-o", str(tmp_path / "a" / "b" / "gl.exr"), *SIZE]) == 2
    assert not (tmp_path / "a").exists()


# --------------------------------------------------------------------------------- CLI defects


def test_render_reference_and_convert_create_the_output_folder(tmp_path, capsys):
    asset = scratched_quad(tmp_path)
    assert main(["render", str(asset), "-o", str(tmp_path / "r" / "1" / "gl.png"), *SIZE]) == 0
    assert main(["reference", "render", str(asset), "-o", str(tmp_path / "f" / "2" / "ref.exr"), *SIZE,
                 "--workers", "1"]) == 0
    assert main(["convert", str(asset), str(tmp_path / "c" / "3" / "quad.usda")]) == 0
    assert (tmp_path / "r/1/gl.png").is_file() and (tmp_path / "f/2/ref.exr").is_file()
    assert (tmp_path / "c/3/quad.usda").is_file()


def test_samples_list_into_head_ends_without_a_traceback():
    """`burnish samples list | head -0`: the reader has gone before the first write.

    Closed before anything is read, so the listing (about 3 KiB, one buffered write at exit) must
    hit the closed pipe: with `head -1` instead, whether the write lands before the reader leaves
    is a race (exit 0 or 141 are both clean), and the test measured the race, not the handler."""
    process = subprocess.Popen([sys.executable, "-m", "burnish", "samples", "list"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()              # the reader leaves before the first line
    stderr = process.stderr.read().decode()
    assert process.wait(timeout=60) == 141
    assert "Traceback" not in stderr and "BrokenPipeError" not in stderr, stderr


@pytest.mark.parametrize("keep", [4, 40], ids=["inside-signature", "inside-IHDR"])
def test_truncated_png_is_called_truncated(tmp_path, capsys, keep):
    asset = scratched_quad(tmp_path)
    image = tmp_path / "quad-scratch.png"
    image.write_bytes(image.read_bytes()[:keep])
    assert main(["render", str(asset), "-o", str(tmp_path / "x.exr"), *SIZE]) == 2
    error = capsys.readouterr().err
    assert "/images/0" in error and "truncated or corrupt PNG" in error and "not a PNG or JPEG" not in error


@pytest.mark.parametrize("kept", ['{"extras": ' + "[" * 980 + "]" * 980 + "}", '{"extras": [1, '],
                         ids=["980-deep", "malformed"])
def test_usd_layer_with_hostile_kept_json_gives_a_clean_error(tmp_path, capsys, kept):
    """customLayerData's copy of the glTF extras is the asset's text too: depth-limited, parsed cleanly."""
    pytest.importorskip("pxr")
    from pxr import Sdf

    from burnish.tools.usd.conventions import JSON_KEY

    asset = scratched_quad(tmp_path)
    assert main(["convert", str(asset), str(tmp_path / "twin.usda")]) == 0
    layer = Sdf.Layer.FindOrOpen(str(tmp_path / "twin.usda"))
    layer.customLayerData = {**layer.customLayerData, JSON_KEY: kept}
    layer.Save()
    capsys.readouterr()
    assert main(["convert", str(tmp_path / "twin.usda"), str(tmp_path / "back" / "quad.gltf")]) == 2
    error = capsys.readouterr().err.strip()
    assert "customLayerData" in error and JSON_KEY in error and "not valid JSON" in error and "\n" not in error, error
    assert not (tmp_path / "back").exists()
