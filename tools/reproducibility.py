"""Check the committed generated files as another CPU would: the reproducibility pass of the tests.

Files made on one machine (the BRDF vectors, samples/ with its USD twins, the conformance
references, the pinned scratch pixels) must be judged "current" on every other. The last bits
of float64 results depend on two per-CPU choices:

- numpy dispatches its exp/log/pow/trig kernels on the CPU's SIMD features
  (``__cpu_dispatch__``: X86_V3 = AVX2, X86_V4 = AVX-512, …); ``NPY_DISABLE_CPU_FEATURES``
  turns them off, so numpy runs its baseline kernels;
- OpenBLAS picks its kernels per CPU (``np.linalg.norm`` of a 4-vector is a BLAS dot product:
  2 ulps apart between the Haswell and SkylakeX kernels); ``OPENBLAS_CORETYPE`` picks another.

``python -m burnish.tools.reproducibility`` reruns :data:`CHECKS` with every SIMD feature that
numpy dispatches on this machine disabled and OpenBLAS forced onto its oldest kernels, and
prints which. ``bash scripts/dev.sh test`` runs it after the full suite (so ``.ci/run`` does).
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys

#: The tests whose verdict must not depend on the CPU (pytest node ids, repository-relative).
CHECKS = (
    "conformance/tests/test_vectors.py::test_vectors_file_is_current",
    "conformance/tests/test_cli.py::test_vectors_check_passes_and_fails",
    "tools/tests/test_samples.py::test_committed_samples_are_current",   # USD twins included
    "tools/tests/test_samples_compare.py",
    "conformance/tests/test_conform_cases.py::test_reference_present_and_made_by_the_reference_renderer",
    "conformance/tests/test_conform_cases.py::test_usd_twin_cases_reuse_their_originals_references",
    "tools/tests/test_scratches.py::test_pixels_are_pinned",
    "tools/tests/test_scratches.py::test_sidecar_regenerates_the_map",
)

#: OpenBLAS kernels every machine of an architecture can run (x86-64: SSE4.2, numpy's X86_V2
#: baseline; ARMv8 without SVE), so the pass differs from the kernels picked for this CPU.
OPENBLAS_BASELINE = {"x86_64": "Nehalem", "AMD64": "Nehalem", "aarch64": "ARMV8", "arm64": "ARMV8"}


def dispatched_features() -> list[str]:
    """The SIMD features numpy dispatches on that this CPU has (what NPY_DISABLE_CPU_FEATURES can turn off)."""
    try:
        from numpy._core import _multiarray_umath as umath    # numpy ≥ 2
    except ImportError:                                        # numpy 1.x
        from numpy.core import _multiarray_umath as umath
    return [name for name in umath.__cpu_dispatch__ if umath.__cpu_features__.get(name)]


def environment() -> dict[str, str]:
    """The variables of the SIMD-disabled pass (only those that apply on this machine)."""
    variables = {}
    features = dispatched_features()
    if features:
        variables["NPY_DISABLE_CPU_FEATURES"] = " ".join(features)
    core = OPENBLAS_BASELINE.get(platform.machine())
    if core:
        variables["OPENBLAS_CORETYPE"] = core
    return variables


def main(argv: list[str] | None = None) -> int:
    variables = environment()
    shown = ", ".join(f"{key}={value!r}" for key, value in variables.items()) or "nothing to disable"
    print(f"[reproducibility] rerunning {len(CHECKS)} checks as a CPU without this one's SIMD kernels: {shown}",
          flush=True)
    env = {**os.environ, **variables}
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *(argv or []), *CHECKS]
    check = subprocess.run([sys.executable, "-c", "from burnish.tools.reproducibility import dispatched_features;"
                            "print(' '.join(dispatched_features()) or '(none)')"], env=env,
                           capture_output=True, text=True)
    print(f"[reproducibility] numpy still dispatches on: {check.stdout.strip() or check.stderr.strip()}", flush=True)
    return subprocess.run(command, env=env).returncode


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
