"""Write ``samples/`` from code, and check that the committed files are current.

Everything under ``samples/`` is generated: the assets, their USD twins (``usd/``), their
scratch maps and sidecars, the environments, the invalid assets with their expected messages,
``index.json`` (the samples and their views, for the conformance suite) and the README tables. The same code gives the same
bytes; :func:`check` rebuilds into a temporary folder and compares file by file.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from burnish.errors import UsageError
from burnish.outputs import write_atomic

from . import compare, environments, readme, scene_kit, textures, usd_twins
from .scenes import invalid as scenes_invalid
from .catalog import InvalidSample, Sample
from .scenes import all_invalid, all_samples
from .gltf_writer import GltfBuilder, dumps

REPO = Path(__file__).resolve().parents[2]
SAMPLES_DIR = REPO / "samples"
BUDGET_BYTES = 30 * 1024 * 1024          # all of samples/ (issue 5)


@dataclass
class Plan:
    """What one build writes."""

    samples: list[Sample]
    invalid: list[InvalidSample]
    textures: list[str]
    environments: list[str]
    full: bool = True


def plan(only: list[str] | None = None) -> Plan:
    """The samples (all, or those named in ``only``) and everything they need."""
    samples, invalid = all_samples(), all_invalid()
    if only:
        known = {s.name for s in samples} | {s.name for s in invalid}
        unknown = [name for name in only if name not in known]
        if unknown:
            raise UsageError(f"unknown sample{'s' if len(unknown) > 1 else ''}: {', '.join(unknown)} "
                             "(burnish samples list shows the names)")
        samples = [s for s in samples if s.name in only]
        invalid = [s for s in invalid if s.name in only]
    needed = sorted({t for s in samples for t in s.textures} | {t for s in invalid for t in s.textures})
    envs = sorted(environments.ENVIRONMENTS) if not only else sorted({e for s in samples for e in s.environments})
    if not only:
        needed = sorted(textures.TEXTURES)
    return Plan(samples, invalid, needed, envs, full=not only)


def _write(folder: Path, relative: str, data: bytes, written: list[str]) -> None:
    path = folder / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, data)
    written.append(relative)


def build_sample(sample: Sample, folder: Path, glb: bool | None = None) -> dict[str, bytes]:
    """The files of one sample, as {relative path: bytes} (textures must already be in ``folder``).

    glb : None gives the sample's own format; False a ``NAME.gltf`` + ``NAME.bin`` with external
    images whatever the sample is (the USD twin of a .glb sample is converted from that).
    """
    glb = sample.glb if glb is None else glb
    gltf = GltfBuilder(sample.name)
    sample.make(gltf, scene_kit.Assets(gltf, folder, embed=glb, aspect=sample.size[0] / sample.size[1]))
    gltf.extras = {"burnish": {"sample": sample.name, "title": sample.title,
                               "views": [view.to_json() for view in sample.views]}}
    if glb:
        return {f"{sample.name}.glb": gltf.to_glb()}
    json_bytes, bin_bytes = gltf.to_gltf(f"{sample.name}.bin")
    return {f"{sample.name}.gltf": json_bytes, f"{sample.name}.bin": bin_bytes}


def build_invalid(sample: InvalidSample) -> dict[str, bytes]:
    return {f"invalid/{sample.file}": sample.make(),
            f"invalid/{sample.name}.expected.txt": scenes_invalid.expected_text(sample).encode()}


def index_json(p: Plan) -> bytes:
    record = {
        "about": "burnish sample assets; made by `burnish samples build`, do not edit (see README.md)",
        "samples": [s.to_json() for s in all_samples()],
        "environments": [{"name": e.name, "file": f"environments/{e.name}.exr", "description": e.description,
                          "size": [e.width, e.width // 2]} for e in environments.ENVIRONMENTS.values()],
        "textures": [{"name": t.name, "file": t.file, "description": t.description}
                     for t in textures.TEXTURES.values()],
        "invalid": [{"name": s.name, "file": f"invalid/{s.file}", "expected": f"invalid/{s.name}.expected.txt",
                     "title": s.title} for s in all_invalid()],
    }
    return dumps(record)


def build(folder: Path = SAMPLES_DIR, only: list[str] | None = None, *, progress: bool = False,
          prune: bool = True) -> list[str]:
    """Write the samples into ``folder``; returns the relative paths written.

    All or nothing: every file is made in a temporary folder beside ``folder`` and moved into
    ``folder`` (one rename each) only once all were made, so a failure leaves ``folder`` as it was.
    A full build (no ``only``) also removes files under ``folder`` that it did not write
    (everything there is generated) when ``prune``.
    """
    folder.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".{folder.name}-build-", dir=folder.parent) as tmp:
        made = Path(tmp)
        written = _build_into(made, only, progress=progress)
        for relative in written:
            target = folder / relative
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(made / relative, target)
    if plan(only).full and prune:
        for stale in sorted(set(_files(folder)) - set(written)):
            (folder / stale).unlink()
    return written


def _build_into(folder: Path, only: list[str] | None = None, *, progress: bool = False) -> list[str]:
    """Write the samples into ``folder`` (a fresh one); returns the relative paths written."""
    p = plan(only)
    folder.mkdir(parents=True, exist_ok=True)
    written: list[str] = []
    steps = ([("texture", name) for name in p.textures] + [("environment", name) for name in p.environments]
             + [("sample", s) for s in p.samples] + [("invalid", s) for s in p.invalid] + [("docs", None)])
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(steps), desc="samples", unit="file", leave=False, disable=None)
    try:
        for kind, item in steps:
            if bar is not None:
                bar.set_postfix_str(item if isinstance(item, str) else getattr(item, "name", kind), refresh=False)
            if kind == "texture":
                written += [str(path.relative_to(folder)) for path in textures.write(textures.TEXTURES[item], folder)]
            elif kind == "environment":
                spec = environments.ENVIRONMENTS[item]
                target = folder / "environments" / f"{item}.exr"
                target.parent.mkdir(parents=True, exist_ok=True)
                environments.write_exr(target, environments.render(spec))
                written.append(f"environments/{item}.exr")
            elif kind == "sample":
                for relative, data in build_sample(item, folder).items():
                    _write(folder, relative, data, written)
                for relative, data in usd_twins.build_twin(item, folder, build_sample).items():
                    _write(folder, relative, data, written)   # converted from the files just written
            elif kind == "invalid":
                for relative, data in build_invalid(item).items():
                    _write(folder, relative, data, written)
            else:
                _write(folder, "index.json", index_json(p), written)
                _write(folder, "README.md", readme.samples_readme().encode(), written)
                _write(folder, "invalid/README.md", readme.invalid_readme().encode(), written)
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return written


def _files(folder: Path) -> list[str]:
    return sorted(str(path.relative_to(folder)) for path in folder.rglob("*") if path.is_file())


@dataclass
class CheckResult:
    stale: list[str]           # differ from the rebuild
    missing: list[str]         # the rebuild writes them, the folder lacks them
    extra: list[str]           # in the folder, not written by a full rebuild
    notes: dict[str, str]

    @property
    def ok(self) -> bool:
        return not (self.stale or self.missing or self.extra)


def check(folder: Path = SAMPLES_DIR, only: list[str] | None = None, *, progress: bool = False) -> CheckResult:
    """Rebuild into a temporary folder and compare with ``folder``: bytes where the content is
    integer-exact, numbers within the tolerances of :mod:`~burnish.tools.samples.compare` elsewhere,
    so the verdict does not depend on the CPU."""
    with tempfile.TemporaryDirectory(prefix="burnish-samples-") as tmp:
        fresh = Path(tmp)
        written = _build_into(fresh, only, progress=progress)
        stale, missing, notes = [], [], {}
        for relative in sorted(written):
            current = folder / relative
            if not current.is_file():
                missing.append(relative)
            elif (why := compare.difference(current, fresh / relative, current_root=folder, fresh_root=fresh)):
                stale.append(relative)
                notes[relative] = why
        extra = sorted(set(_files(folder)) - set(written)) if not only and folder.is_dir() else []
    return CheckResult(stale, missing, extra, notes)


def total_bytes(folder: Path = SAMPLES_DIR) -> int:
    return sum(path.stat().st_size for path in folder.rglob("*") if path.is_file())
