"""The budget arithmetic (runner/budget.py) and the failure diagnosis (runner/diagnose.py) on
constructed images, and on the viewer's own renders in wrong configurations (needs GL)."""

import numpy as np
import pytest

from burnish.conformance.runner.budget import allowance, linear_terms
from burnish.conformance.runner.cases import load_cases
from burnish.conformance.runner.compare import compare
from burnish.conformance.runner.diagnose import diagnose
from burnish.conformance.runner.references import load_reference

TOLERANCE = {"parts": {"float32": {"abs": 1e-3, "rel": 1e-2, "reason": "r"}, "filtering": {"abs": 0.0, "rel": 2e-2, "reason": "r"},
                       "edgeCoverage": {"abs": 0.1, "rel": 0.25, "reason": "r"},
                       "referenceNoise": {"k": 4.0, "reason": "r"}},
             "failShare": {"interior": 0.0, "edge": 0.0, "reason": "r"}}


def test_budget_sums_the_parts_that_apply_to_each_coverage_class():
    assert linear_terms(TOLERANCE, edge=False) == pytest.approx((1e-3, 3e-2))
    assert linear_terms(TOLERANCE, edge=True) == pytest.approx((0.101, 0.28))
    reference = np.full((1, 2, 3), 2.0)
    variance = np.full((1, 2, 3), 0.01)
    bound = allowance(reference, variance, TOLERANCE, np.array([[False, True]]))
    z = 4.0 * np.sqrt(0.02)
    assert bound[0, 0] == pytest.approx(1e-3 + 0.06 + z) and bound[0, 1] == pytest.approx(0.101 + 0.56 + z)


def test_diagnosis_names_clipping_of_a_clamped_image():
    case = load_cases("fig12-scratched-plate-punctual", twins=False)[0]
    ref = load_reference(case)
    assert ref.radiance.max() > 2.0   # the highlight exceeds 1: a clamped image must lose it
    clipped = np.minimum(ref.radiance, 1.0)
    result = compare(case.id, ref.radiance, clipped, ref.coverage, case.tolerance, with_flip=False)
    assert not result.passed and "clipping" in " ".join(result.reasons)


def test_diagnosis_names_a_systematic_shift_and_stays_quiet_on_noise():
    rng = np.random.default_rng(3)
    reference = rng.uniform(0.2, 1.0, (40, 40, 3))
    fail = np.ones((40, 40), bool)
    assert any("systematic shift" in c for c in diagnose(reference, reference * 1.3, fail))
    noisy = reference * rng.uniform(0.8, 1.2, reference.shape)
    assert not any("shift" in c for c in diagnose(reference, noisy, fail))


PUNCTUAL = [c for c in load_cases(twins=False) if not c.monte_carlo]


def test_trilinear_mipmapping_passes_or_is_named(tmp_path, capsys):
    """Done-when of issue 12: every case rendered with trilinear mipmapping (every sampler set to
    LINEAR_MIPMAP_LINEAR) either passes, or `conform check` names mipmapping. Punctual cases:
    the environment cases take minutes each through the diagnosis and carry the viewer's own bias
    (burnish.conformance.runner.viewer.VIEWER_ENVIRONMENT_BIAS)."""
    import json

    from burnish.cli import main

    ids = [c.id for c in PUNCTUAL]
    assert main(["conform", "render", *ids, "-o", str(tmp_path), "--texture-filtering", "trilinear"]) == 0
    main(["conform", "check", str(tmp_path), "--level", "punctual", "--report", str(tmp_path / "r"), "--no-flip"])
    capsys.readouterr()
    results = json.loads((tmp_path / "r" / "results.json").read_text())["cases"]
    failed = [r for r in results if not r["passed"]]
    assert len(failed) >= 10, "trilinear mipmapping should fail many cases: the §6.5 rule is a requirement"
    unnamed = [r["case"] for r in failed if not any("mipmapping" in c for c in r.get("likely_causes", []))]
    assert not unnamed, f"failed without naming mipmapping: {unnamed}"
