"""conformance/vectors/brdf.json (format 2) is current, CPU-independent, and covers what spec §6.2 lists."""

import json
import os
import subprocess
import sys

import numpy as np

from burnish.conformance import testvectors


def _stored():
    with open(testvectors.VECTORS_PATH, encoding="utf-8") as handle:
        return json.load(handle)


def test_vectors_file_is_current():
    problems = testvectors.compare(_stored(), testvectors.build_vectors())
    assert not problems, "\n".join(problems[:10]) + "\nrun `burnish model vectors`"


def _dispatched_features():
    """The SIMD targets numpy dispatches to on this CPU (numpy.show_runtime()'s "found")."""
    from numpy._core import _multiarray_umath as umath

    return [name for name in umath.__cpu_dispatch__ if umath.__cpu_features__.get(name)]


def test_vectors_check_passes_with_the_simd_kernels_of_another_cpu():
    """The file written here is current for a CPU with none of this CPU's dispatched SIMD targets.

    NPY_DISABLE_CPU_FEATURES makes numpy use its baseline kernels, whose exp/log/sin differ in
    the last bits (format 1 failed here at 1e-12: /brdf/764/f, 1.1e-11 relative); the stored
    tolerance (tolerance.float64) must absorb that. Without a dispatched target the check is
    still run, against the same kernels.
    """
    features = _dispatched_features()
    env = dict(os.environ, NPY_DISABLE_CPU_FEATURES=" ".join(features))
    code = ("import json, sys; from burnish.conformance import testvectors as t; "
            "p = t.compare(json.load(open(t.VECTORS_PATH)), t.build_vectors()); "
            "print('\\n'.join(p[:5])); sys.exit(1 if p else 0)")
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, f"with {features} disabled:\n{result.stdout}{result.stderr[-2000:]}"


def test_stored_tolerance_is_the_one_the_check_uses():
    tolerance = _stored()["tolerance"]["float64"]
    assert (tolerance["rtol"], tolerance["atol"]) == (testvectors.CURRENT_RTOL, testvectors.CURRENT_ATOL)
    assert tolerance["reason"]


def test_vectors_cover_what_the_issue_asks():
    document = testvectors.build_vectors()
    brdf = document["brdf"]
    assert len(brdf) + len(document["warps"]) + len(document["texels"]) >= 2000
    assert {c["distribution"] for c in brdf} == {"ashikhmin-shirley", "ward", "ggx"}
    assert {c["deformation"] for c in brdf} == {"none", "linear", "smooth"}
    assert any(c["energyConserving"] for c in brdf)
    assert any(c["params"] == [1e5, 1e3] for c in brdf) and any(c["params"] == [0.0, 0.0] for c in brdf)
    assert any(max(abs(x) for x in c["delta"]) > 0.98 for c in brdf)
    assert sum(c["f"] == [0.0, 0.0, 0.0] for c in brdf) > 10, "hard cases with a zero BRDF are present"


def test_format2_sections_cover_frames_lookups_and_thresholds():
    """Each category of issue 12 item 7 is present with the configurations that discriminate."""
    d = testvectors.build_vectors()
    frames = d["frames"]
    assert any(not c["frontFacing"] for c in frames) and any(c["tangentW"] < 0 for c in frames)
    assert any(c["normalTexel"] is not None and c["normalBits"] == 8 for c in frames)
    assert any(c["normalTexel"] is not None and c["normalBits"] == 16 and c["normalScale"] != 1 for c in frames)
    assert any(c["tangent"] == [0.0, 0.0, 0.0] for c in frames), "a zero tangent (degenerate UVs)"
    ggx = d["ggxParameters"]
    assert any(c["alphaFloored"][1] > c["alphaB"] for c in ggx), "a roughness under the §3.2 floor"
    assert any(c["anisotropyTexel"] is not None for c in ggx) and any(c["anisotropy"] is None for c in ggx)
    assert {(c["wrapS"], c["wrapT"]) for c in d["sampling"]} == {(s, t) for s in testvectors.WRAPS
                                                                 for t in testvectors.WRAPS}
    assert {d["images"][c["image"]]["bits"] for c in d["sampling"]} == {8, 16}
    lookups = d["scratchLookups"]
    assert any(c["transform"] and min(c["transform"]["scale"]) < 0 for c in lookups)
    assert any(c["wrapS"] == testvectors.MIRRORED_REPEAT and 1.0 < c["uv"][0] < 2.0 for c in lookups)
    assert any(c["transform"] and c["transform"]["rotation"] != 0 for c in d["anisotropyLookups"])
    probes = {c["probe"] for c in d["thresholds"]}
    assert {"length2 above", "length2 below", "z above", "z below", "z at", "clamp above", "clamp below"} <= probes


def test_threshold_probes_land_on_the_side_they_name():
    for case in testvectors.build_vectors()["thresholds"]:
        length = np.hypot(*case["delta"])
        if case["probe"] in ("length2 below", "z below", "z at"):
            assert case["delta"] == [0.0, 0.0], case
        elif case["probe"] == "clamp above":
            assert abs(length - 0.99) < 1e-12, case
        elif case["probe"] == "z above":      # valid, and tilted past the clamp
            assert abs(length - 0.99) < 1e-12, case
        else:
            assert 0.0 < length < 0.99, case


def test_cone_point_flags_and_skips_agree_with_spec_6_2():
    """conePoint marks p' = C' (tested, spec §3.5's rule); skip lists only the flagged smooth rim cases."""
    d = testvectors.build_vectors()
    cone = [c for s in ("warps", "brdf") for c in d[s] if c.get("conePoint")]
    assert len(cone) == 15 + 55 and not any("skip" in c for c in cone)
    skipped = [c for s in testvectors.SECTIONS for c in d[s] if "skip" in c]
    assert len(skipped) == 11
    assert all(c["deformation"] == "smooth" and c["energyConserving"] and c["skip"] for c in skipped)


def test_compare_reports_a_changed_value():
    document = testvectors.build_vectors()
    changed = json.loads(json.dumps(document))
    changed["brdf"][7]["D"] *= 1.0 + 1e-7
    assert testvectors.compare(changed, document) == [
        f"/brdf/7/D: stored {changed['brdf'][7]['D']!r}, model gives {document['brdf'][7]['D']!r}"]


def test_compare_accepts_last_bit_differences():
    document = testvectors.build_vectors()
    changed = json.loads(json.dumps(document))
    changed["brdf"][7]["D"] *= 1.0 + 1e-11
    assert testvectors.compare(changed, document) == []
