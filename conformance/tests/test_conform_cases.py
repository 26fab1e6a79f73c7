"""The case files are valid, and every case has a stored reference made by the CPU reference renderer."""

import json

import jsonschema
import pytest

from burnish.conformance.runner.cases import CASES_DIR, REFERENCES_DIR, load_cases, schema
from burnish.conformance.runner.references import is_current, reference_paths

CASES = load_cases(twins=False)
TWINS = [c for c in load_cases() if c.original is not None]


def test_case_schema_is_a_valid_draft_2020_12_schema():
    jsonschema.Draft202012Validator.check_schema(schema())


def test_cases_cover_every_sample_and_at_least_30():
    assert len(CASES) >= 30
    index = json.loads((CASES_DIR.parent.parent / "samples" / "index.json").read_text())
    assets = {c.data["asset"] for c in CASES}
    for sample in index["samples"]:
        assert f"samples/{sample['file']}" in assets, sample["name"]
    assert any(c.monte_carlo for c in CASES) and any(not c.monte_carlo for c in CASES)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_case_tolerance_is_a_budget_of_reasoned_parts(case):
    """Issue 12: each tolerance is a sum of named parts, each with its number and reason, and no
    part (nor the fail share) is derived from an implementation's measured error."""
    from burnish.conformance.runner.budget import missing_parts

    tol = case.tolerance
    assert not missing_parts(tol, case.monte_carlo)
    assert ("referenceNoise" in tol["parts"]) == case.monte_carlo
    texts = [part["reason"] for part in tol["parts"].values()] + [tol["failShare"]["reason"]]
    texts += [region["reason"] for region in tol.get("regions", [])]
    for text in texts:
        assert len(text) >= 40
        assert "measured viewer" not in text and "viewer fail share" not in text, text
    assert "measured" not in case.data, "the measured block of the calibrated tolerances is gone"


def test_environment_cases_include_environment_only_ones():
    """Every bug that changes environment shading must be caught with the lights off."""
    only = [c for c in CASES if c.monte_carlo and not c.data["lights"]]
    assert len(only) >= 6
    assert {c.data["environment"]["file"] for c in only} >= {"samples/environments/outdoor.exr"}


def test_invalid_case_is_rejected_with_its_pointer(tmp_path):
    from burnish.errors import UsageError

    data = json.loads(CASES[0].path.read_text())
    data["size"] = [8, 8]
    path = tmp_path / f"{data['id']}.json"
    path.write_text(json.dumps(data))
    with pytest.raises(UsageError, match="/size/0"):
        load_cases(folder=tmp_path)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_reference_present_and_made_by_the_reference_renderer(case):
    paths = reference_paths(case.id)
    assert paths["radiance"].is_file() and paths["coverage"].is_file()
    assert paths["variance"].is_file() == case.monte_carlo
    meta = json.loads(paths["metadata"].read_text())
    assert meta["renderer"] == "burnish.conformance.reference"
    assert meta["case"] == case.id and meta["seed"] == case.data["reference"]["seed"]
    assert "wall_time_s" in meta and "code_sha256" in meta
    assert is_current(case), "stale reference: run burnish conform regenerate"


def test_references_folder_is_small():
    total = sum(p.stat().st_size for p in REFERENCES_DIR.iterdir())
    assert total < 20 * 2 ** 20


def test_usd_twin_cases_reuse_their_originals_references():
    """Issue 7: the viewer's render of a USD twin is judged by its glTF original's reference."""
    index = json.loads((CASES_DIR.parent.parent / "samples" / "index.json").read_text())
    with_twin = {f"samples/{s['file']}" for s in index["samples"] if s.get("usd")}
    expected = {c.id + ".usd" for c in CASES if c.data["asset"] in with_twin}
    assert {t.id for t in TWINS} == expected and len(expected) >= 10
    for twin in TWINS:
        assert twin.data["asset"].startswith("samples/usd/") and twin.reference_case is twin.original
        assert twin.tolerance == twin.original.tolerance


def test_old_format_case_upgrades_to_a_valid_budget(tmp_path):
    """A case file in the calibrated format of before issue 12 (as other branches may still add)
    becomes a valid budget case with `python -m burnish.conformance.runner.upgrade`."""
    from burnish.conformance.runner.cases import load_case
    from burnish.conformance.runner.upgrade import upgrade
    from burnish.errors import UsageError

    data = json.loads(CASES[0].path.read_text())
    data["tolerance"] = {"interior": {"abs": 2e-3, "rel": 1e-2, "reason": "old"}, "edge": {"abs": 1e-2, "rel": 5e-2, "reason": "old"},
                         "failShare": {"interior": 1e-3, "edge": 1e-2, "reason": "old"}, "flip": {"mean": 0.01, "reason": "old"}}
    data["measured"] = {"viewer_flip_mean": 0.001}
    path = tmp_path / f"{data['id']}.json"
    path.write_text(json.dumps(data))
    with pytest.raises(UsageError, match="measured|tolerance"):
        load_case(path)
    assert upgrade(path) and not upgrade(path)
    case = load_case(path)
    assert "measured" not in case.data and "float32" in case.tolerance["parts"]
