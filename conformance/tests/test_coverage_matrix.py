"""The coverage matrix of conformance/README.md ("Coverage of the inputs"), checked both ways.

Structure: every property of the extension's schema that a renderer reads and every core input
of issue 12 item 8 has a row; each row names an existing case and an existing planted bug.
Proof: each row's bug, rendered by the viewer on its case, fails it (the unmodified viewer
passing every case is test_conform_route's). Needs GL (EGL; CI installs Mesa); one render per
distinct (bug, case) pair, about a second each on llvmpipe.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "conformance" / "README.md"
SCHEMA = ROOT / "schema" / "material.EXT_materials_scratched_anisotropy.schema.json"
#: Schema properties no renderer reads (nothing to render, so nothing to cover).
NOT_RENDERED = {"extensions", "extras"}
#: The core inputs issue 12 item 8 lists, and the texture inputs the renderers read besides (row names start with these).
CORE_INPUTS = ("`baseColorFactor`", "`baseColorTexture`", "`metallicFactor` 0 (dielectric)",
               "`metallicFactor` 0.5 (partly metallic)", "Fresnel on a dielectric", "`roughnessFactor`", "`metallicRoughnessTexture`",
               "`normalTexture.scale`", "`TEXCOORD_1`", "`energyConserving`", "directional light", "point light",
               "spot light", "wrap mode REPEAT", "wrap mode MIRRORED_REPEAT", "wrap mode CLAMP_TO_EDGE",
               "`KHR_materials_anisotropy` anisotropyTexture", "`occlusionTexture`", "`emissiveFactor`",
               "`emissiveTexture`")


def matrix_rows() -> list[tuple[str, str, str, str]]:
    """(input, case, value, bug) of every row of the README's table, backticks kept on the input only."""
    text = README.read_text(encoding="utf-8")
    section = text.split("## Coverage of the inputs", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in section.splitlines():
        cells = [cell.strip() for cell in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
        if len(cells) == 4 and cells[0] not in ("input", "---"):
            rows.append((cells[0], cells[1].strip("`"), cells[2], cells[3].strip("`")))
    return rows


ROWS = matrix_rows()


def test_matrix_has_a_row_for_every_schema_property_and_core_input():
    """No input without a row: the schema's properties (but extensions, extras) and the core inputs of issue 12."""
    inputs = [row[0] for row in ROWS]
    assert len(ROWS) >= 30, f"the table has {len(ROWS)} rows: the README section did not parse"
    properties = set(json.loads(SCHEMA.read_text(encoding="utf-8"))["properties"]) - NOT_RENDERED
    missing = [name for name in sorted(properties) if not any(row.startswith(f"`{name}") for row in inputs)]
    assert not missing, f"schema properties without a row in the coverage matrix: {missing}"
    missing = [name for name in CORE_INPUTS if not any(row.startswith(name) for row in inputs)]
    assert not missing, f"core inputs without a row in the coverage matrix: {missing}"


def test_matrix_names_existing_cases_and_planted_bugs():
    """Each row's case is a case file and its bug a mutant, so no row can point at nothing."""
    from burnish.conformance.mutants.coverage import planted_bug
    from burnish.conformance.runner.cases import load_cases

    cases = {case.id for case in load_cases(twins=False)}
    for inputs, case, value, bug in ROWS:
        assert case in cases, f"{inputs}: no case {case!r}"
        assert value, f"{inputs}: the row says no value"
        planted_bug(bug)   # raises KeyError naming the known bugs


PAIRS = sorted({(bug, case) for _, case, _, bug in ROWS})


@pytest.mark.parametrize("bug,case_id", PAIRS, ids=[f"{bug}@{case}" for bug, case in PAIRS])
def test_planted_bug_fails_the_case_its_row_names(bug, case_id):
    """The bug of a row, drawn by the viewer, fails the row's case: the case does see that input."""
    from burnish.conformance.mutants import candidate_function
    from burnish.conformance.mutants.coverage import planted_bug
    from burnish.conformance.runner.cases import load_cases
    from burnish.conformance.runner.compare import compare
    from burnish.conformance.runner.references import load_reference

    case = next(c for c in load_cases(twins=False) if c.id == case_id)
    ref = load_reference(case)
    result = compare(case.id, ref.radiance, candidate_function(planted_bug(bug))(case), ref.coverage, case.tolerance,
                     ref.variance, with_flip=False, candidate_variance=ref.candidate_variance(case.tolerance))
    assert not result.passed, f"{bug} passes {case_id}: the row's input is not proven"
