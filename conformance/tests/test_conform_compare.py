"""The comparison: NaN fails, copies of the references pass `check`, a perturbed one fails,
`regenerate` refuses to overwrite current references."""

import shutil

import numpy as np

from burnish.cli import main
from burnish.conformance.runner.cases import load_cases
from burnish.conformance.runner.compare import compare
from burnish.conformance.runner.references import load_reference, reference_paths

CASE = load_cases("fig12-scratched-plate-punctual")[0]
MC_CASE = load_cases("fig03-exponents-studio")[0]


def test_nan_candidate_fails():
    ref = load_reference(CASE)
    candidate = ref.radiance.copy()
    candidate[3, 5, 1] = np.nan
    result = compare(CASE.id, ref.radiance, candidate, ref.coverage, CASE.tolerance, ref.variance)
    assert not result.passed and "non-finite" in result.reasons[0]
    candidate[3, 5, 1] = np.inf
    assert not compare(CASE.id, ref.radiance, candidate, ref.coverage, CASE.tolerance).passed


def test_reference_against_itself_passes_with_zero_error():
    ref = load_reference(MC_CASE)
    result = compare(MC_CASE.id, ref.radiance, ref.radiance, ref.coverage, MC_CASE.tolerance, ref.variance,
                     candidate_variance=ref.candidate_variance(MC_CASE.tolerance))
    assert result.passed and result.stats["max_abs_error"] == 0.0 and result.stats["flip_mean"] == 0.0


def test_wrong_size_fails_without_calling_flip():
    ref = load_reference(CASE)
    result = compare(CASE.id, ref.radiance, ref.radiance[:-1], ref.coverage, CASE.tolerance)
    assert not result.passed and "differs" in result.reasons[0]


def _copy_references(folder, cases):
    for case in cases:
        shutil.copy(reference_paths(case.id)["radiance"], folder / f"{case.id}.exr")


def test_check_passes_on_copies_and_fails_on_a_perturbed_image(tmp_path, capsys):
    cases = load_cases("hard-*", twins=False)
    _copy_references(tmp_path, cases)
    assert main(["conform", "check", str(tmp_path), "--cases", "hard-*", "--report", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "index.html").is_file()
    from burnish.conformance.reference.output import read_exr, write_exr

    path = tmp_path / "hard-invalid-texels-punctual.exr"
    image = read_exr(path)[..., :3]
    image[20:60, 40:100] *= 1.1          # a 10 % error over a region
    write_exr(path, image)
    assert main(["conform", "check", str(tmp_path), "--cases", "hard-*"]) == 1
    assert "FAIL" in capsys.readouterr().out


def test_check_missing_image_fails(tmp_path):
    assert main(["conform", "check", str(tmp_path), "--cases", CASE.id]) == 1


def test_regenerate_refuses_without_force_when_unchanged(capsys):
    assert main(["conform", "regenerate", "--cases", CASE.id]) == 2
    assert "up to date" in capsys.readouterr().out
