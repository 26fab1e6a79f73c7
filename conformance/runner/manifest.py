"""The conformance manifest (``burnish conform list --json``): every case with every value resolved.

An engine renders a case from its manifest entry alone; nothing is left to a default. The shape
is documented in ``conformance/README.md`` ("The manifest"); :data:`FORMAT` and :data:`VERSION`
name it. The contract each key stands for is spec §6.4–§6.5.

Feature levels (:data:`LEVELS`): a glTF case under punctual lights only counts toward
``punctual``; a glTF case with an environment toward ``environment``; the USD twin of a case
(``ID.usd``: the sample's USD stage, judged by the glTF original's reference) toward ``usd`` and
its original's level; a case at a distance (it carries ``footprint``, spec §6.7) toward ``distance``
as well as its lighting's. An engine claims a set of levels and must pass every case whose levels
all lie in that set (``burnish conform check --level ...``).
"""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

import numpy as np

from .cases import ROOT
from .viewer import DEFAULT_SAMPLES

FORMAT = "burnish-conformance-manifest"
VERSION = 1
#: Feature levels an engine may claim, in the order the README's table lists them.
LEVELS = ("punctual", "environment", "usd", "distance")
#: The claim ``conform check`` judges when none is given: every glTF case.
DEFAULT_CLAIM = ("punctual", "environment")
#: The environment mapping every case uses (formula in conformance/README.md and spec §6.4).
ENVIRONMENT_CONVENTION = "burnish-latlong"
#: §6.5: bilinear filtering of the base level, the sampler's wrap modes, no mipmaps.
TEXTURE_FILTERING = "bilinear-base-level"
#: §6.7: at a distance the renderer filters the minified scratch map its own way (the base level
#: elsewhere, as §6.5).
FOOTPRINT_FILTERING = "own-minification"
SUBPIXEL_POSITIONS = "stratum-centres"


def case_levels(case) -> list[str]:
    """The feature levels a case counts toward (see the module docstring)."""
    levels = ["environment" if case.monte_carlo else "punctual"]
    if case.original is not None:
        levels.insert(0, "usd")
    if case.at_distance:
        levels.append("distance")
    return levels


def judged_in(case, claim) -> bool:
    """Whether a claim (a set of levels) includes ``case``."""
    return set(case_levels(case)) <= set(claim)


def _gltf_json(path: Path) -> dict:
    """The JSON chunk of a .gltf or .glb file (only what the camera bookkeeping needs)."""
    data = path.read_bytes()
    if path.suffix.lower() == ".glb":
        length, kind = struct.unpack_from("<II", data, 12)
        if kind != 0x4E4F534A:   # "JSON"
            raise ValueError(f"{path}: the first GLB chunk is not JSON")
        return json.loads(data[20:20 + length])
    return json.loads(data)


def camera_nodes(path: Path) -> list[tuple[int, int]]:
    """(node index, camera index) of the camera nodes in the order the loader lists cameras:
    depth first from the drawn scene's roots, children in their listed order (what a case's
    ``camera`` index counts)."""
    doc = _gltf_json(path)
    nodes = doc.get("nodes", [])
    scenes = doc.get("scenes", [])
    parents = {child for node in nodes for child in node.get("children", [])}
    if scenes:
        roots = scenes[doc.get("scene", 0)].get("nodes", [])
    else:
        roots = [i for i in range(len(nodes)) if i not in parents]
    found, stack = [], list(reversed(roots))
    while stack:
        index = stack.pop()
        node = nodes[index]
        if "camera" in node:
            found.append((index, node["camera"]))
        stack.extend(reversed(node.get("children", [])))
    return found


def _round(values, digits=12):
    return [float(round(float(v), digits)) for v in np.ravel(values)]


def camera_entry(case, scene) -> dict:
    """The camera of ``case`` as explicit data (eye, target, up, matrix, projection)."""
    from burnish.conformance.reference.camera import camera_axes

    index = case.data["camera"]
    camera = scene.cameras[index]
    position, right, up, back = camera_axes(camera)
    to_world = np.eye(4)
    to_world[:3, 0], to_world[:3, 1], to_world[:3, 2], to_world[:3, 3] = right, up, back, position
    width, height = case.size
    entry = {"index": index, "name": camera.name, "type": camera.type,
             "eye": _round(position), "target": _round(position - back), "up": _round(up),
             "cameraToWorld": [_round(row) for row in to_world], "aspect": width / height,
             "znear": float(camera.znear), "zfar": None if camera.zfar is None else float(camera.zfar)}
    if camera.type == "perspective":
        entry["yfov"] = float(camera.yfov)
    else:
        entry.update({"ymag": float(camera.ymag), "xmag": float(camera.ymag) * width / height})
    if case.asset.suffix.lower() in (".gltf", ".glb"):
        nodes = camera_nodes(case.asset)
        if index < len(nodes):
            entry["gltfNode"], entry["gltfCamera"] = nodes[index]
    return entry


def case_entry(case) -> dict:
    """One resolved manifest entry (the loader runs: the camera comes from the asset)."""
    scene = case.scene()
    env = case.data["environment"]
    environment = None
    if env is not None:
        environment = {"file": env["file"], "convention": ENVIRONMENT_CONVENTION,
                       "rotationDegrees": float(env["rotationDegrees"]), "intensity": float(env["intensity"])}
    reference = case.reference_case
    footprint = case.data.get("footprint")
    entry = {
        "id": case.id,
        "description": case.data["description"],
        "asset": case.data["asset"],
        "levels": case_levels(case),
        "judgedBy": reference.id,
        "size": list(case.size),
        "supersample": int(case.data["supersample"]),
        "subpixelPositions": SUBPIXEL_POSITIONS,
        "camera": camera_entry(case, scene),
        "lights": bool(case.data["lights"]),
        "lightCount": len(scene.lights),
        "shadows": False,
        "environment": environment,
        "background": "environment" if env is not None else [0.0, 0.0, 0.0],
        "textureFiltering": FOOTPRINT_FILTERING if footprint else TEXTURE_FILTERING,
        "technique": case.data["technique"],
        "output": {"file": f"{case.id}.exr", "encoding": "linear-radiance", "channels": "RGB",
                   "alpha": "ignored"},
        "reference": f"conformance/references/{reference.id}.exr",
        "viewerSamples": int(case.data.get("viewer", {}).get("samples", DEFAULT_SAMPLES)),
    }
    if footprint:
        # What the reference averages and how the image is judged (spec §6.7), so that an engine
        # need not read the case file.
        entry["footprint"] = {"referenceSupersample": int(footprint["referenceSupersample"]),
                              "judgedBy": "box means", "boxes": [r["box"] for r in case.tolerance.get("regions", [])]}
    return entry


def manifest(cases) -> dict:
    """The whole manifest for ``cases`` (see the module docstring)."""
    return {"format": FORMAT, "version": VERSION, "root": str(ROOT), "levels": list(LEVELS),
            "cases": [case_entry(c) for c in cases]}


def check_finite(entry) -> None:
    """Raise ValueError if a manifest entry holds a NaN or an infinity (JSON cannot carry them)."""
    def walk(value, where):
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"{entry['id']}: {where}: {value} is not finite")
        if isinstance(value, dict):
            for k, v in value.items():
                walk(v, f"{where}/{k}")
        elif isinstance(value, list):
            for i, v in enumerate(value):
                walk(v, f"{where}/{i}")
    walk(entry, "")
