"""The fuzzing harness in the test suite: a short seeded run over every target, and the saved findings replayed.

:mod:`burnish.tools.fuzz` mutates the samples (JSON, GLB and buffer bytes, USD text) and
classifies each outcome: loaded, refused with one of burnish's own errors (expected), or a
finding (any other exception, a hang, the canary outside the asset's folder read, or validate
passing what the loader refuses). Long runs are ``burnish bench fuzz``; here a fixed seed
gives the same few hundred inputs on every run, and every folder under ``fuzz_regressions/``
(a crasher found by a long run, fixed since) must now end as loaded or expected.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from burnish.tools import fuzz
from burnish.tools.fuzz import targets as fuzz_targets

REGRESSIONS = sorted(path.parent for path in (Path(__file__).parent / "fuzz_regressions").glob("*/finding.json"))
# 60 inputs per target, 300 in all: about 15 s on one core here; enough to reach every stage of
# each reader (each sample is a seed; about one input in six loads fully).
SHORT_RUN = 60


@pytest.fixture(scope="module")
def seeds():
    return fuzz.load_seeds()


@pytest.mark.parametrize("target", fuzz.TARGETS)
def test_short_seeded_fuzz_run_has_no_unexpected_outcome(seeds, target):
    """Inputs 0 … 59 of each target under seed 10: every outcome is loaded or a clean burnish error."""
    workspace = fuzz.Workspace()
    outcomes = []
    try:
        for index in range(SHORT_RUN):
            base, files = fuzz.input_for(seeds, target, 10, index, workspace)
            outcomes.append((index, base.name, fuzz.check_one(target, workspace, files)))
    finally:
        workspace.clear()
        workspace.close()
    findings = [f"#{index} ({name}): {o.kind}: {o.message[:300]}" for index, name, o in outcomes if o.status == "finding"]
    assert findings == []
    statuses = {o.status for _, _, o in outcomes}
    assert statuses == {"ok", "expected"}, f"the run must both load and refuse inputs, got {statuses}"


def test_inputs_are_a_function_of_seed_target_and_index(seeds):
    """The same (seed, target, index) gives the same files, so a finding can be regenerated from its record."""
    workspace = fuzz.Workspace()
    try:
        first = fuzz.input_for(seeds, "gltf-load", 3, 17, workspace)[1]
        again = fuzz.input_for(seeds, "gltf-load", 3, 17, workspace)[1]
        other = fuzz.input_for(seeds, "gltf-load", 3, 18, workspace)[1]
    finally:
        workspace.close()
    assert first == again and first != other


def test_an_unexpected_exception_is_a_finding(monkeypatch):
    """The rule itself: a KeyError from a target is a finding, a SceneError is expected, a leaked canary is a finding."""
    from burnish.scene.errors import SceneError

    workspace = fuzz.Workspace()
    try:
        for raised, status in ((KeyError("x"), "finding"), (SceneError("clean"), "expected"),
                               (SceneError(workspace.token), "finding")):
            def run_target(target, workspace, files, raised=raised):
                raise raised
            monkeypatch.setattr(fuzz_targets, "run_target", run_target)   # where check_one finds it
            assert fuzz.check_one("gltf-load", workspace, {"case.gltf": b"{}"}).status == status
    finally:
        workspace.close()


@pytest.mark.parametrize("folder", REGRESSIONS, ids=[path.name for path in REGRESSIONS])
def test_saved_fuzz_finding_no_longer_fails(folder):
    """A crasher a long fuzz run found (input files + finding.json) is now loaded or refused cleanly."""
    target, files = fuzz.read_regression(folder)
    workspace = fuzz.Workspace()
    try:
        outcome = fuzz.check_one(target, workspace, files)
    finally:
        workspace.close()
    assert outcome.status in ("ok", "expected"), f"{outcome.kind}: {outcome.message}\n{outcome.trace}"
