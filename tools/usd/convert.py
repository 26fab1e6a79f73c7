"""``burnish convert``'s engine: glTF ⇄ USD, picked by the file suffixes.

=====================  ========================================  ==================================
input                  output                                    module
=====================  ========================================  ==================================
``.gltf``, ``.glb``    ``.usda``, ``.usdc``, ``.usd``, ``.usdz``  :mod:`~burnish.tools.usd.from_gltf`
``.usda`` … ``.usdz``  ``.gltf``, ``.glb``                       :mod:`~burnish.tools.usd.to_gltf`
=====================  ========================================  ==================================

The conventions (st = (u, 1 − v), KHR_texture_transform ↔ UsdTransform2d, cameras, light
units, exact values in customData) are in :mod:`burnish.tools.usd.conventions`; the material
network in :mod:`burnish.tools.usd.materials`. A round trip glTF → USD → glTF keeps every
extension property bit for bit and the geometry to float32 (st's 1 − v rounds once each way).
"""

from __future__ import annotations

import os
from pathlib import Path

from burnish.errors import UsageError
from burnish.outputs import NewFiles

GLTF_SUFFIXES = (".gltf", ".glb")
USD_SUFFIXES = (".usda", ".usdc", ".usd", ".usdz")


def convert(source: str | os.PathLike, target: str | os.PathLike, *, copy_images: bool = True) -> list[str]:
    """Convert ``source`` to ``target``; returns the warnings (what was not converted, and why).

    copy_images : glTF → USD only: False makes the stage reference the glTF's image files where
    they are, by a path relative to ``target`` (``../textures/x.png``), instead of copying them
    beside it. Embedded images are still extracted; ``.usdz`` always packs its images.

    Raises
    ------
    UsageError
        Unsupported suffixes, the same format on both sides, a missing input,
        or an input that does not load (:class:`~burnish.scene.errors.SceneError`).
    """
    source, target = Path(source), Path(target)
    ins, outs = source.suffix.lower(), target.suffix.lower()
    allowed = ", ".join(GLTF_SUFFIXES + USD_SUFFIXES)
    for path, suffix in ((source, ins), (target, outs)):
        if suffix not in GLTF_SUFFIXES + USD_SUFFIXES:
            raise UsageError(f"{path}: unknown suffix {suffix or '(none)'!r} (allowed: {allowed})")
    if (ins in GLTF_SUFFIXES) == (outs in GLTF_SUFFIXES):
        raise UsageError(f"{source} → {target}: both are {'glTF' if ins in GLTF_SUFFIXES else 'USD'}; "
                         "convert goes from glTF to USD or from USD to glTF")
    if not source.is_file():
        raise UsageError(f"{source}: file not found")
    if target.parent.exists() and not target.parent.is_dir():
        raise UsageError(f"{target}: {target.parent} is a file, not a folder")
    if source.resolve() == target.resolve():
        raise UsageError(f"{target}: the output would overwrite the input")
    with NewFiles() as created:   # the output folder, made here, goes again if the conversion fails
        created.folder(target.parent)
        if ins in GLTF_SUFFIXES:
            from burnish.tools.usd.from_gltf import gltf_to_usd

            return gltf_to_usd(source, target, copy_images=copy_images)
        from burnish.tools.usd.to_gltf import usd_to_gltf

        return usd_to_gltf(source, target)
