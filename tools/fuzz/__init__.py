"""Structure-aware fuzzing of burnish's readers: the glTF loader, the validator, the USD reader, both converters.

Every input is a sample (``samples/*.gltf|.glb``, ``samples/invalid/*.gltf``, the USD twins
as ``.usda`` text) changed by a few seeded mutations that know the format:

- **JSON** (``.gltf`` and a GLB's JSON chunk): a value replaced by one from :data:`INTERESTING`
  (0, −1, huge and tiny numbers, a 400-digit integer, wrong types, deep nesting), a key
  deleted, an array element duplicated, an index pushed past its array, a number scaled, a
  ``uri`` pointed at a hostile path (:func:`hostile_paths`), a subtree copied elsewhere;
- **binary** (``.bin`` buffers, whole ``.glb`` files): bits flipped, 32-bit words set to edge
  values, truncation, GLB chunk lengths changed;
- **USD text** (``.usda``): numbers replaced, ``@asset@`` paths pointed at hostile paths,
  lines deleted or repeated, tokens swapped, the file truncated.

An input ``i`` of target ``T`` with seed ``S`` is a pure function of ``(S, T, i)``, so a
finding can be regenerated from its record.

The rule for exceptions: only burnish's own clean errors (:class:`burnish.errors.UsageError`
and its subclasses such as ``SceneError``, and :class:`burnish.errors.CheckFailed`) are
*expected*. Anything else (``KeyError``, ``RecursionError``, ``Tf.ErrorException``,
``MemoryError``, …) is a finding, and so are: an input that takes longer than the time limit
(a hang), an error message or output file holding the bytes of the canary file that sits
just outside the asset's folder (a read outside the folder), and for the ``validate``
target, a file that ``burnish validate`` passes with 0 errors but the loader refuses.

Findings are written as folders (the input files and ``finding.json``); copied into
``tools/tests/fuzz_regressions/`` they are replayed by ``tools/tests/test_fuzz.py``.

The harness is three modules: :mod:`burnish.tools.fuzz.mutators` (seeds and mutations),
:mod:`burnish.tools.fuzz.targets` (the workspace, the targets, the rule) and this one (the
runner: inputs by index, tallies, saved findings).
"""

from __future__ import annotations

import json
import os
import random
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

# The three concerns live in their own modules; their public names are this module's too, so
# ``burnish bench fuzz`` and the tests need only ``burnish.tools.fuzz``.
from .mutators import (CANARY_NAME, INTERESTING, ROOT, SAMPLES, Seed, hostile_paths, load_seeds,  # noqa: F401
                            mutate, mutate_bytes, mutate_json, mutate_usda, usd_seeds)
from .targets import (DEFAULT_TIME_LIMIT_S, EXPECTED, TARGETS, Disagreement, Outcome, Timeout,  # noqa: F401
                           Workspace, check_one, kinds_for, run_target, time_limit)

REGRESSIONS = ROOT / "tools" / "tests" / "fuzz_regressions"
PROGRESS_EVERY = 250        # inputs between tally lines of a long run


def input_for(seeds: list[Seed], target: str, seed: int, index: int, workspace: Workspace) -> tuple[Seed, dict]:
    """Input ``index`` of ``target`` under ``seed``: a pure function of the three (module docstring)."""
    rng = random.Random(f"{seed}:{target}:{index}")
    pool = [s for s in seeds if s.kind in kinds_for(target)]
    base = rng.choice(pool)
    return base, mutate(base, rng, workspace)


def save_finding(folder: Path, target: str, seed: int, index: int, base: Seed, files: dict[str, bytes],
                 outcome: Outcome) -> Path:
    """Write a finding as ``folder/TARGET-SEED-INDEX/`` (its files and ``finding.json``)."""
    where = folder / f"{target}-{seed}-{index}"
    where.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        (where / name).parent.mkdir(parents=True, exist_ok=True)
        (where / name).write_bytes(data)
    def relative(text: str) -> str:   # no machine paths in a record that may be committed
        return text.replace(str(ROOT) + os.sep, "").replace(str(Path(tempfile.gettempdir())), "<tmp>")

    record = {"target": target, "seed": seed, "index": index, "sample": base.name, "exception": outcome.kind,
              "message": relative(outcome.message), "traceback": relative(outcome.trace),
              "replay": f"burnish bench fuzz --replay {where}"}
    (where / "finding.json").write_text(json.dumps(record, indent=1) + "\n")
    return where


def read_regression(folder: Path) -> tuple[str, dict[str, bytes]]:
    """(target, files) of a saved finding (``finding.json`` and the input files beside it)."""
    record = json.loads((folder / "finding.json").read_text())
    files = {path.relative_to(folder).as_posix(): path.read_bytes() for path in folder.rglob("*")
             if path.is_file() and path.name != "finding.json"}
    return record["target"], files


@dataclass
class Tally:
    inputs: int = 0
    ok: int = 0
    expected: int = 0
    findings: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def line(self, target: str) -> str:
        rate = self.inputs / self.seconds if self.seconds else 0.0
        return (f"{target:12s} inputs {self.inputs:6d}  loaded {self.ok:6d}  refused cleanly {self.expected:6d}  "
                f"unexpected {len(self.findings):3d}  ({self.seconds:.0f} s, {rate:.1f}/s)")


def fuzz(targets, count: int, seed: int, *, findings: Path | None = None, time_limit_s: float = DEFAULT_TIME_LIMIT_S,
         start: int = 0, progress: bool = False, on_finding=None, on_progress=None) -> dict[str, Tally]:
    """Run ``count`` inputs per target (indices ``start`` …); returns a :class:`Tally` per target.

    ``on_finding(line)`` is called for each finding, ``on_progress(line)`` every
    :data:`PROGRESS_EVERY` inputs with the running tally (so a long run that is stopped still
    leaves its counts in the log).
    """
    seeds = load_seeds()
    workspace = Workspace()
    tallies = {}
    try:
        for target in targets:
            tally = tallies[target] = Tally()
            began = time.perf_counter()
            indices = range(start, start + count)
            if progress:
                from tqdm import tqdm

                indices = tqdm(indices, desc=target, unit="input", leave=True)
            for index in indices:
                base, files = input_for(seeds, target, seed, index, workspace)
                outcome = check_one(target, workspace, files, time_limit_s)
                tally.inputs += 1
                if outcome.status == "ok":
                    tally.ok += 1
                elif outcome.status == "expected":
                    tally.expected += 1
                else:
                    tally.findings.append(f"{target} #{index} ({base.name}): {outcome.kind}: "
                                          f"{outcome.message.splitlines()[0] if outcome.message else ''}"[:300])
                    if findings is not None:
                        save_finding(findings, target, seed, index, base, files, outcome)
                    if on_finding is not None:
                        on_finding(tally.findings[-1])
                if on_progress is not None and tally.inputs % PROGRESS_EVERY == 0:
                    tally.seconds = time.perf_counter() - began
                    on_progress(tally.line(target))
            tally.seconds = time.perf_counter() - began
    finally:
        workspace.clear()
        workspace.close()
    return tallies
