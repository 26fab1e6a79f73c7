"""The far-field bench's ablations (viewer/farfield_bench.py --parts) against the current shaders.

Each ablation is a text substitution in a copy of viewer/shaders; when a shader changes under it,
the substitution must fail loudly, not time a program that no longer differs from the far field.
Configuration: the minification ladder's material (AS, smooth, one scratch map) under the filter
each ablation names; compiled on llvmpipe, not rendered (the bench renders them).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from burnish.scene.loading import load_any
from burnish.viewer.farfield_bench import PARTS
from burnish.viewer.programs import patched_shader_copy
from burnish.viewer.programs import ProgramCache, ShadingOptions, material_defines

LADDER = Path(__file__).resolve().parents[2] / "samples" / "minification-ladder.gltf"


def test_every_ablation_matches_the_shaders_once_and_compiles(ctx, tmp_path):
    """Every PARTS entry's substitutions occur exactly once in today's shaders and the ablated
    surface program compiles, for the ladder's scratched material."""
    material = load_any(LADDER).materials[0]
    for k, (name, (scratch_filter, substitutions, _)) in enumerate(PARTS.items()):
        shaders = patched_shader_copy(tmp_path / str(k), substitutions, "farfield_bench --parts (PARTS)")
        defines = material_defines(material, ShadingOptions(scratch_filter=scratch_filter))
        assert ("USE_SCRATCH_FARFIELD" in defines) == (scratch_filter == "farfield"), name
        cache = ProgramCache(ctx, search_dirs=(shaders,))
        try:
            cache.get("surface.vert", "surface.frag", defines)
        finally:
            cache.release()


def test_a_stale_ablation_raises(tmp_path):
    """A substitution whose text is not in the shaders raises instead of timing the far field."""
    with pytest.raises(RuntimeError, match=r"farfield_bench --parts \(PARTS\): lobe.glsl contains .* 0 times"):
        patched_shader_copy(tmp_path, (("lobe.glsl", "text that no shader contains", ""),),
                            "farfield_bench --parts (PARTS)")
