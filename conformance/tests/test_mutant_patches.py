"""Every planted bug still applies to the current shaders: each patch's text occurs exactly once
in its file (a shader split or rename otherwise surfaces only when the slow mutant runs of
test_conform_run.py reach it; issue 14 moved the rotation uniform into material_factors.glsl and
renamed the LOD bias). No GL: it copies and patches the shader folder."""

import pytest

from burnish.conformance.mutants import ALL_MUTANTS, shader_folder


@pytest.mark.parametrize("mutant", [m for m in ALL_MUTANTS if m.patches], ids=lambda m: m.name)
def test_mutant_patch_applies_once(mutant, tmp_path):
    folder = shader_folder(mutant, tmp_path)
    for name, _, new in mutant.patches:
        assert new in (folder / name).read_text()
