"""Conformance cases: ``conformance/cases/*.json``, their schema, and the scene each describes.

A case is renderer-agnostic: an asset, a camera index, an image size, the anti-aliasing pattern
(N × N box-filtered samples at the stratum centres), the environment (file, rotation about +Y in
degrees, intensity) or none, punctual lights on or off, the technique and the output space
(always ``linear-radiance``), plus the tolerances with the reason for each number. See
``case.schema.json`` for the exact format.
"""

from __future__ import annotations

import fnmatch
import json
import math
from dataclasses import dataclass
from pathlib import Path

from burnish.errors import UsageError

#: The repository root (asset paths in cases are relative to it).
ROOT = Path(__file__).resolve().parent.parent.parent
CASES_DIR = ROOT / "conformance" / "cases"
REFERENCES_DIR = ROOT / "conformance" / "references"
SCHEMA_PATH = CASES_DIR / "case.schema.json"


@dataclass(frozen=True)
class Case:
    """One case file, parsed. ``data`` is the JSON object as written.

    A USD twin case (id ``ORIGINAL.usd``) renders the sample's USD twin (``samples/usd/``) with
    everything else of its glTF original, and is judged against the original's reference with
    the original's tolerances: a stage must render like the asset it was converted from.
    """

    id: str
    data: dict
    path: Path
    original: "Case | None" = None

    @property
    def reference_case(self) -> "Case":
        """The case whose stored reference judges this one (itself, or a twin's original)."""
        return self.original if self.original is not None else self

    @property
    def asset(self) -> Path:
        return ROOT / self.data["asset"]

    @property
    def size(self) -> tuple[int, int]:
        return tuple(self.data["size"])

    @property
    def monte_carlo(self) -> bool:
        """True when an environment lights the case (the reference is a Monte Carlo estimate)."""
        return self.data["environment"] is not None

    @property
    def at_distance(self) -> bool:
        """True for a case at a distance (spec §6.7): it carries ``footprint`` and is judged against
        the pixel-footprint average, through box means, with the renderer's own minification."""
        return "footprint" in self.data

    @property
    def tolerance(self) -> dict:
        return self.data["tolerance"]

    def scene(self):
        """The scene model of this case: asset, environment, lights on or off."""
        from burnish.scene.environment import load_environment
        from burnish.scene.loading import load_any as load

        env = self.data["environment"]
        environment = None
        if env is not None:
            environment = load_environment(ROOT / env["file"], math.radians(env["rotationDegrees"]),
                                           env["intensity"])
        scene = load(self.asset, environment=environment)
        if not self.data["lights"]:
            scene.lights = []
        camera = self.data["camera"]
        if not 0 <= camera < len(scene.cameras):
            raise UsageError(f"{self.path.name}: camera {camera}: {self.data['asset']} has "
                             f"{len(scene.cameras)} camera(s)")
        return scene

    def parameters_digest(self) -> str:
        """A hash of everything in the case that the reference image depends on (not the tolerances)."""
        import hashlib

        keys = ("asset", "camera", "size", "supersample", "environment", "lights", "technique", "reference")
        parameters = {k: self.data[k] for k in keys}
        if self.at_distance:   # only cases at a distance have a footprint: the other digests stay as they were
            parameters["footprint"] = self.data["footprint"]["referenceSupersample"]
        text = json.dumps(parameters, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()


def schema() -> dict:
    return json.loads(SCHEMA_PATH.read_text())


def validate_case(data: dict, where: str) -> None:
    """Raise UsageError naming the file and JSON pointer of the first schema violation."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema())
    errors = sorted(validator.iter_errors(data), key=lambda e: list(e.absolute_path))
    if errors:
        error = errors[0]
        pointer = "/" + "/".join(str(p) for p in error.absolute_path)
        raise UsageError(f"{where}: {pointer}: {error.message}")
    if not (ROOT / data["asset"]).is_file():
        raise UsageError(f"{where}: /asset: {data['asset']} does not exist")
    env = data["environment"]
    if env is not None and not (ROOT / env["file"]).is_file():
        raise UsageError(f"{where}: /environment/file: {env['file']} does not exist")
    from .budget import missing_parts

    missing = missing_parts(data["tolerance"], env is not None)
    if missing:
        raise UsageError(f"{where}: /tolerance/parts: {', '.join(missing)} required "
                         f"({'a Monte Carlo case' if env is not None else 'every case'}; conformance/README.md, Tolerances)")


def load_case(path: Path) -> Case:
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise UsageError(f"{path}: cannot read the case: {error}") from error
    where = path.name
    validate_case(data, where)
    if data["id"] != path.stem:
        raise UsageError(f"{where}: /id: {data['id']!r} must equal the file name {path.stem!r}")
    return Case(data["id"], data, path)


def usd_twins() -> dict[str, str]:
    """{glTF asset path: USD twin path}, both relative to the repository, from samples/index.json."""
    index = ROOT / "samples" / "index.json"
    if not index.is_file():
        return {}
    samples = json.loads(index.read_text()).get("samples", [])
    return {f"samples/{s['file']}": f"samples/{s['usd']}" for s in samples if s.get("usd")}


def load_cases(pattern: str | None = None, folder: Path = CASES_DIR, twins: bool = True) -> list[Case]:
    """Every case in ``folder`` whose id matches the glob ``pattern`` (all when None), sorted by id.

    With ``twins``, each case whose asset has a USD twin is followed by its twin case
    (``ID.usd``, see :class:`Case`).
    """
    paths = sorted(p for p in Path(folder).glob("*.json") if p.name != SCHEMA_PATH.name)
    cases = []
    twin_of = usd_twins() if twins else {}
    for original in (load_case(p) for p in paths):
        cases.append(original)
        twin = twin_of.get(original.data["asset"])
        if twin is not None:
            cases.append(Case(f"{original.id}.usd", {**original.data, "asset": twin, "id": f"{original.id}.usd"},
                              original.path, original))
    cases = [c for c in cases if pattern is None or fnmatch.fnmatch(c.id, pattern)]
    if not cases:
        raise UsageError(f"no case matches {pattern!r} in {folder}")
    return cases
