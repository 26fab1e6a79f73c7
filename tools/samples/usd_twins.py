"""The USD twins of the samples: ``samples/usd/NAME.usdc``, made by ``burnish convert``'s engine.

A twin is the sample's glTF asset converted to binary USD (usdc: 8× smaller than text for these
meshes, byte-identical across builds; `burnish convert NAME.usdc NAME.usda` shows it as text)
(:func:`burnish.tools.usd.convert.convert`)
with ``copy_images=False``: its UsdUVTextures read the shared scratch maps as
``../textures/NAME.png``, so no image is stored twice. The layer holds no timestamp and no
absolute path (the converter records the source's file name only), so the same sample gives
the same bytes on every machine.

A ``.glb`` sample carries its images inside; its twin is converted from the same scene built
as a ``.gltf`` with external images (in a temporary folder holding copies of those textures),
and the layer's ``source`` then names the ``.glb``. The embedded images are the PNG files'
bytes, so both describe the same scene.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from .catalog import Sample


def build_twin(sample: Sample, folder: Path, make_gltf) -> dict[str, bytes]:
    """{``usd/NAME.usdc``: bytes} for one sample whose glTF files are already in ``folder``.

    make_gltf : ``(sample, folder, glb) -> {relative path: bytes}``, the glTF build
    (:func:`~burnish.tools.samples.build.build_sample`; a ``.glb`` sample is rebuilt with
    ``glb=False``).
    """
    from burnish.tools.usd.convert import convert

    relative = sample.usd
    if relative is None:
        return {}
    if not sample.glb:
        # Converted in place: the image paths are relative to samples/usd/, so ../textures/.
        target = folder / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        convert(folder / sample.file, target, copy_images=False)   # warnings: see burnish convert
        return {relative: target.read_bytes()}
    with tempfile.TemporaryDirectory(prefix="burnish-usd-twin-") as tmp:
        scratch = Path(tmp)
        for name in sample.textures:
            copy = scratch / "textures" / f"{name}.png"
            copy.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(folder / "textures" / f"{name}.png", copy)
        for file, data in make_gltf(sample, scratch, False).items():
            (scratch / file).write_bytes(data)
        target = scratch / relative
        target.parent.mkdir(parents=True)
        convert(scratch / f"{sample.name}.gltf", target, copy_images=False)
        _name_source(target, sample.file)
        return {relative: target.read_bytes()}


def _name_source(layer_path: Path, name: str) -> None:
    """Set the layer's ``customLayerData.source`` (the converter wrote the stand-in .gltf's name)."""
    from pxr import Sdf

    layer = Sdf.Layer.OpenAsAnonymous(str(layer_path))   # not the registry's cached copy
    data = dict(layer.customLayerData)
    data["source"] = name
    layer.customLayerData = data
    layer.Export(str(layer_path))
