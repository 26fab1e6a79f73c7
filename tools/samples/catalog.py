"""What a sample is: its name, what it shows, what it needs, and how to render it.

A sample is one asset (``samples/NAME.gltf`` + ``NAME.bin``, or ``samples/NAME.glb``) made by
its ``make`` function. ``views`` are the renders it is meant for: a camera of the asset, an
environment or none, punctual lights on or off. They are written to ``samples/index.json`` for
the conformance suite and the README: glTF has no environment-map property, so the
environment belongs to the view, not the asset (Fig. 13 and 14 are one asset each, with two
views: no environment, and the studio).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

GROUPS = {"paper": "The paper's figures", "features": "Feature matrices", "hard": "Hard cases"}

# Samples besides the paper's figures (which all have one) that get a USD twin, samples/usd/NAME.usdc
# (issue 7), and what each twin exercises in the USD binding. The heavy sphere grids (exponent-grid,
# deformation-modes-scale, distributions-matched, hard-delta-near-clamp, hard-exponents-extreme)
# are left out: as text USD each is 2 to 10 MB, and they add no binding feature over these.
USD_TWINS = {
    "rotation-test": "KHR_texture_transform rotation → UsdTransform2d, slanted tangents",
    "texture-tiling": "KHR_texture_transform tiling, a texCoord override (st1) and a mirroring scale",
    "khr-anisotropy-scratches": "GGX with KHR_materials_anisotropy (anisotropyStrength/Rotation inputs); "
                                "the GLB's embedded image as the shared PNG",
    "energy-furnace": "energyConserving false and true, deformation linear and smooth (eq. (31))",
    "hard-texture-scale": "KHR_texture_transform scale 0.001 and 1000",
    "hard-scratch-scale": "scratchScale 0.001, 1000 and −1",
    "hard-invalid-texels": "invalid texels, read through UsdUVTexture's scale and bias",
    "hard-lights-behind": "UsdLux lights behind and in the plane of the surface",
}


@dataclass(frozen=True)
class View:
    """One intended render of a sample."""

    camera: int = 0
    environment: str | None = None          # a name in environments.ENVIRONMENTS, or None
    lights: bool = True                     # the asset's KHR_lights_punctual lights
    note: str = ""

    def to_json(self) -> dict:
        record = {"camera": self.camera,
                  "environment": None if self.environment is None else f"environments/{self.environment}.exr",
                  "lights": self.lights}
        if self.note:
            record["note"] = self.note
        return record


@dataclass(frozen=True)
class Sample:
    """One valid sample asset.

    name : file stem; title : one line for ``burnish samples list``; shows : what to look
    for (README); features : spec features exercised; figure : the paper figure, or "";
    textures : names in ``textures.TEXTURES``; size : suggested render size (W, H).
    """

    name: str
    group: str
    title: str
    shows: str
    features: tuple[str, ...]
    make: Callable
    textures: tuple[str, ...] = ()
    figure: str = ""
    views: tuple[View, ...] = (View(),)
    size: tuple[int, int] = (256, 256)
    glb: bool = False

    @property
    def file(self) -> str:
        return f"{self.name}.glb" if self.glb else f"{self.name}.gltf"

    @property
    def outputs(self) -> list[str]:
        return [self.file] if self.glb else [self.file, f"{self.name}.bin"]

    @property
    def usd(self) -> str | None:
        """The USD twin under samples/ (``usd/NAME.usdc``), or None where the sample has none."""
        return f"usd/{self.name}.usdc" if self.group == "paper" or self.name in USD_TWINS else None

    @property
    def environments(self) -> list[str]:
        return sorted({view.environment for view in self.views if view.environment})

    def to_json(self) -> dict:
        return {"name": self.name, "file": self.file, "group": self.group, "title": self.title,
                "shows": self.shows, "features": list(self.features), "figure": self.figure,
                "textures": [f"textures/{name}.png" for name in self.textures],
                "size": list(self.size), "views": [view.to_json() for view in self.views], "usd": self.usd}


@dataclass(frozen=True)
class InvalidSample:
    """An asset that must be rejected, with the messages the tools give.

    validate : the exact lines ``burnish validate samples/invalid/FILE`` prints (errors and
    warnings), with FILE as written here; loader : the one-line message of the SceneError
    that ``burnish.scene.gltf.load`` raises, or None where the loader is not expected to reject it
    beyond validate (then its message is validate's first error).
    """

    name: str
    file: str
    title: str
    make: Callable
    validate: tuple[str, ...]
    loader: str | None = None
    textures: tuple[str, ...] = ()

