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


def test_rendering_diagnosis_names_no_fault_that_cannot_change_the_case():
    """A plate without textures (dielectric-grazing-outdoor-env-only) has nothing to mipmap and no
    scratch map to decode as sRGB: a failure there (here 20 % too bright) names neither, without
    rendering. Before, the faults' renders were the viewer's own image there, which a failing
    viewer matched exactly: the SH9 diffuse bias was reported as mipmapping and an sRGB scratch map."""
    from burnish.conformance.runner.diagnose import FAULTS, diagnose_by_rendering, fault_applies

    case = load_cases("dielectric-grazing-outdoor-env-only", twins=False)[0]
    assert not any(fault_applies(name, case.scene()) for name in FAULTS)
    ref = load_reference(case)
    candidate = ref.radiance * 1.2

    def judge(case, image):
        return compare(case.id, image, candidate, ref.coverage, case.tolerance, ref.variance, with_flip=False,
                       candidate_variance=ref.candidate_variance(case.tolerance)).stats["fail_share_interior"]

    share = judge(case, ref.radiance)
    assert share > 0.5, "the brightened plate must fail"
    assert diagnose_by_rendering(case, candidate, share, judge, reference=ref.radiance) == []
    scratched = load_cases("fig12-scratched-plate-outdoor-env-only", twins=False)[0].scene()
    assert all(fault_applies(name, scratched) for name in FAULTS)


#: The cases §6.5 holds to the base level: the cases at a distance (spec §6.7) are judged against a
#: footprint average instead, which mipmapped Δ fails by design (test_conform_distance holds that).
PUNCTUAL = [c for c in load_cases(twins=False) if not c.monte_carlo and not c.at_distance]


def test_trilinear_mipmapping_passes_or_is_named(tmp_path, capsys):
    """Done-when of issue 12: every case rendered with trilinear mipmapping (every sampler set to
    LINEAR_MIPMAP_LINEAR) either passes, or `conform check` names mipmapping. Punctual cases; the
    environment cases are the next test's."""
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


ENVIRONMENT = [c for c in load_cases(twins=False) if c.monte_carlo and not c.at_distance]
#: Environment cases the check below cannot judge at DIAGNOSIS_SAMPLES: the viewer itself, with
#: bilinear base-level sampling, fails them at 64 samples (interior 3.0 % and 0.60 %; at their own
#: 256 it passes them, 0.18 % and 0.06 %). At 256, trilinear fails them (1.83 %, 0.97 %) and
#: `conform check` names mipmapping; those two renders at 256 and their diagnosis would add about
#: 40 s, so CI leaves them to that command:
#: ``burnish conform render 'fig15-close-up-cam[12]*' -o DIR --texture-filtering trilinear`` then
#: ``burnish conform check DIR --cases 'fig15-close-up-cam[12]*'``.
NOISE_LIMITED_AT_DIAGNOSIS_SAMPLES = {"fig15-close-up-cam1-studio", "fig15-close-up-cam2-studio-rot90"}


def test_trilinear_mipmapping_of_environment_cases_passes_or_is_named(tmp_path, capsys):
    """The same done-when for the environment cases, rendered at DIAGNOSIS_SAMPLES (64) instead of
    their 256: the 25 cases take 102 s to render at 256 on two loaded cores, 57 s at 64.

    Why the check stays meaningful at 64: the bilinear base-level viewer passes these cases at 64
    too (all but NOISE_LIMITED_AT_DIAGNOSIS_SAMPLES, fail shares 0–0.45 %), so what fails at 64 is
    the mipmapping, not the noise. `conform check` names it either from the image (the failing
    pixels have lost detail: "textures filtered too wide … mipmapping") or, where it cannot, by
    rendering: against the reference plus the viewer's paired change trilinear − bilinear at 64,
    the candidate's distance is the bilinear viewer's own error at 64, which must be 4 × below its
    error against the reference (runner/diagnose.py). To keep CI near a minute the check runs
    without the rendering diagnosis first and with it only on the failures the image did not
    explain. Measured: 16 of the 19 cases fail (0.7–34 % of the interior), 14 named from the image,
    hard-exponents-extreme-studio and texture-inputs-outdoor-env-only by rendering; 77 s on two
    cores at load 5. Cases without textures are not rendered: there the trilinear render is the bilinear
    one (render_case changes the samplers only), which test_conform_route judges."""
    import json

    from burnish.cli import main
    from burnish.conformance.runner.diagnose import DIAGNOSIS_SAMPLES
    from burnish.conformance.runner.viewer import _textures

    textured = [c.id for c in ENVIRONMENT if _textures(c.scene())]
    assert len(textured) >= 15, "most environment cases have a scratch map: trilinear must be able to change them"
    judged = [i for i in textured if i not in NOISE_LIMITED_AT_DIAGNOSIS_SAMPLES]
    assert main(["conform", "render", *judged, "-o", str(tmp_path), "--texture-filtering", "trilinear",
                 "--samples", str(DIAGNOSIS_SAMPLES)]) == 0

    def check(ids, report, *flags):
        results = []
        for case_id in ids:   # `--cases` takes one glob: one check per case keeps the selection exact
            main(["conform", "check", str(tmp_path), "--cases", case_id, "--report", str(tmp_path / report / case_id),
                  "--no-flip", *flags])
            results += json.loads((tmp_path / report / case_id / "results.json").read_text())["cases"]
        return results

    first = check(judged, "image", "--no-diagnose")
    capsys.readouterr()
    failed = [r for r in first if not r["passed"]]
    assert len(failed) >= 10, "trilinear mipmapping should fail many environment cases: the §6.5 rule is a requirement"
    named = lambda r: any("mipmapping" in c for c in r.get("likely_causes", []))  # noqa: E731
    unexplained = [r["case"] for r in failed if not named(r)]
    second = check(unexplained, "render") if unexplained else []
    capsys.readouterr()
    unnamed = [r["case"] for r in second if not r["passed"] and not named(r)]
    assert not unnamed, f"failed without naming mipmapping: {unnamed}"
