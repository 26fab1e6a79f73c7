"""Likely causes of a failed case, read from the error pattern (``conform check`` prints them).

Each rule looks at the failing pixels only and fires on a signature that the planted bugs and
the deliberately wrong renders of ``conformance/tests/test_conform_diagnose.py`` produce:

- **clipping**: the candidate never exceeds a ceiling near 1 (or its maximum) while the reference
  does where pixels fail: the image was tone mapped, display encoded or clamped before writing;
- **textures filtered too wide**: the candidate has clearly less pixel-to-pixel detail than the
  reference where it fails (high-pass energy below :data:`BLUR_RATIO`): mipmapping (trilinear),
  anisotropic filtering or a blurred scratch map, where §6.5 asks for bilinear sampling of the
  base level;
- **a systematic shift**: nearly all failing pixels err in one direction (:data:`ONE_SIDED`):
  an energy-level error (normalization, Fresnel, intensity or unit of a light or the
  environment, an sRGB decode of a linear map such as the scratch map, eq. (18)).

The image rules cannot tell a mipmapped scratch map from a wrong one: mipmapping does not blur the
image, it shortens Δ where the map is minified. So :func:`diagnose_by_rendering` also renders the
failing case with the reference viewer in each known wrong configuration (:data:`FAULTS`:
trilinear mipmapping; the scratch map decoded as sRGB) that can change it (a case without textures
has nothing to mipmap, one without a scratch map nothing to decode wrongly) and names a
configuration when the candidate agrees with it far better than with the reference
(:data:`MATCH_FACTOR`). That needs GL (EGL, as ``burnish render``); without it the rendering
diagnosis is skipped with a note.

Environment cases: the diagnosis used to render each fault at the case's own sample count (then 512),
2-35 s per render on two loaded cores, for both faults, the second with its shaders compiled
afresh: the 18 environment cases that fail with trilinear mipmapping took 209 s to render once,
so about 7 minutes to diagnose. Now the fault is measured as a change: the viewer renders the
case at :data:`DIAGNOSIS_SAMPLES` both correctly and with the fault, from the same per-pixel
sample sets (its estimator is deterministic per pixel), and the fault's image is the reference
plus that difference. The two renders' noise is largely the same and cancels in the difference,
while the fault's effect (Δ shortened where the map is minified, Δ decoded wrongly) does not
depend on the sample count; a fault that changes nothing leaves the reference, which is never
named. Where the leftover noise hides the change, the count doubles (up to the case's own), and
the first fault named ends the search. Measured on those 18 cases rendered at 512 with trilinear
mipmapping: mipmapping named on all 18 (16 at 64 samples, fig15-close-up-cam1-studio at 128,
hard-exponents-extreme-studio at 256), 113 s for the whole check.

The diagnosis is a hint for the implementer, not part of the verdict.
"""

from __future__ import annotations

import numpy as np

#: Rec. 709 luminance weights.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
#: A ceiling counts as clipping when this share of the failing pixels whose reference exceeds it
#: sit at it (within :data:`CEILING_SLACK` relative).
CLIPPED_SHARE = 0.5
CEILING_SLACK = 2e-3
#: High-pass energy of the candidate over the reference's, over the failing pixels, below which
#: the candidate counts as blurred. Trilinear mipmapping of the cases' textures measures 0.3–0.7
#: here (the test records the figures); bilinear base-level renders measure 0.97–1.03.
BLUR_RATIO = 0.8
#: Share of failing pixels erring in the same direction that makes a shift systematic.
ONE_SIDED = 0.85
#: Fewest failing pixels for a pattern to mean anything.
MIN_PIXELS = 20


def _luminance(image):
    return np.asarray(image, np.float64)[..., :3] @ LUMINANCE


def high_pass(luminance):
    """|L − 3 × 3 box mean of L| (H, W), edges replicated: the pixel-to-pixel detail."""
    padded = np.pad(luminance, 1, mode="edge")
    h, w = luminance.shape
    box = sum(padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)) / 9.0
    return np.abs(luminance - box)


def blur_ratio(reference, candidate, mask) -> float:
    """Σ high-pass(candidate) / Σ high-pass(reference) over ``mask`` (nan when the reference is flat)."""
    r, c = high_pass(_luminance(reference)), high_pass(_luminance(candidate))
    total = float(r[mask].sum())
    return float(c[mask].sum()) / total if total > 0.0 else float("nan")


def diagnose(reference, candidate, fail, coverage=None) -> list[str]:
    """Likely causes (strings) of the failures ``fail`` ((H, W) bool); empty when none is recognized."""
    fail = np.asarray(fail, bool)
    if fail.sum() < MIN_PIXELS:
        return []
    causes = []
    r, c = _luminance(reference), _luminance(candidate)
    ceiling = float(np.max(candidate[..., :3]))
    above = fail & (np.max(reference[..., :3], axis=-1) > ceiling * (1.0 + CEILING_SLACK))
    at_ceiling = np.max(candidate[..., :3], axis=-1) >= ceiling * (1.0 - CEILING_SLACK)
    if above.sum() >= MIN_PIXELS and (at_ceiling & above).sum() >= CLIPPED_SHARE * above.sum():
        causes.append(f"clipping: the image never exceeds {ceiling:.4g} while the reference reaches "
                      f"{float(np.max(reference)):.4g}; write unclamped linear radiance (no tone map, no "
                      "display encoding) as float EXR")
    ratio = blur_ratio(reference, candidate, fail)
    if ratio < BLUR_RATIO:
        causes.append(f"textures filtered too wide: {ratio:.0%} of the reference's pixel-to-pixel detail where "
                      "pixels fail; mipmapping (trilinear), anisotropic filtering or a blurred scratch map? "
                      "The cases require bilinear sampling of the base level, no mipmaps (spec §6.5)")
    brighter = float(np.mean(c[fail] > r[fail]))
    if max(brighter, 1.0 - brighter) >= ONE_SIDED:
        factor = float(np.median(c[fail] / np.maximum(r[fail], 1e-12)))
        causes.append(f"a systematic shift: {max(brighter, 1 - brighter):.0%} of the failing pixels are "
                      f"{'brighter' if brighter > 0.5 else 'darker'} (median ×{factor:.3g}); an energy-level "
                      "error (normalization, Fresnel, light or environment intensity), a linear map "
                      "(the scratch map, eq. (18)) decoded as sRGB, or, lit by an environment, prefiltered "
                      "lookups that spread a bright source into its surroundings?")
    return causes


#: Known wrong configurations the viewer can render: name → (render_case keyword arguments or a
#: mutant name, the message naming the cause).
FAULTS = {
    "mipmaps": ({"texture_filtering": "trilinear"}, None,
                "mipmapping: the image matches the reference viewer with trilinear mipmapping (fail share {fault:.2%} "
                "against it, {ref:.2%} against the reference); the cases require bilinear sampling of the base level, "
                "no mipmaps, whatever the samplers say (spec §6.5)"),
    "srgb-scratch-map": ({}, "srgb-scratch-map",
                         "the scratch map decoded as sRGB: the image matches the reference viewer with an sRGB-decoded "
                         "scratch map (fail share {fault:.2%} against it, {ref:.2%} against the reference); read it as "
                         "linear data (eq. (18))"),
}
#: A fault is named when the candidate's interior fail share against the fault's render is below
#: this fraction of its fail share against the reference.
MATCH_FACTOR = 0.25
#: Environment samples per shading point of the diagnosis's paired renders of an environment case
#: (module docstring): a quarter of the cases' 256 (an eighth of the 512 they had when the figures
#: below were measured).
DIAGNOSIS_SAMPLES = 64


def fault_applies(name: str, scene) -> bool:
    """Whether fault ``name`` of :data:`FAULTS` can change a render of ``scene`` at all."""
    from .viewer import _textures

    if name == "mipmaps":
        return bool(_textures(scene))
    if name == "srgb-scratch-map":
        return any(m.scratched is not None and m.scratched.scratch is not None for m in scene.materials)
    raise KeyError(f"no fault {name!r}; known: {', '.join(FAULTS)}")


def diagnose_by_rendering(case, candidate, reference_fail_share: float, judge, reference=None) -> list[str]:
    """Causes named by re-rendering ``case`` in each :data:`FAULTS` configuration that applies to it,
    in order, up to the first one named (a failure 4 × closer to one fault than to the reference
    needs no second).

    judge(case, image_as_reference) → interior fail share of ``candidate`` against that image (the
    case's budget and the reference's variance). reference : (H, W, 3), the stored reference, which
    environment cases need: the fault's image there is the reference plus the fault's paired change
    at :data:`DIAGNOSIS_SAMPLES`, doubled up to the case's own count while the change explains part
    of the failure but not enough to name it (its paired renders' leftover noise can hide it).
    """
    try:
        from burnish.conformance.mutants import by_name, candidate_function

        from .viewer import DEFAULT_SAMPLES, render_case
    except ImportError as error:   # pragma: no cover - GL stack missing
        return [f"(rendering diagnosis skipped: {error})"]
    if case.monte_carlo and reference is None:
        raise ValueError(f"{case.id}: an environment case's diagnosis needs its reference image")
    scene = case.scene()
    case_samples = case.data.get("viewer", {}).get("samples", DEFAULT_SAMPLES)
    correct = {}
    for name, (kwargs, mutant, message) in FAULTS.items():
        if not fault_applies(name, scene):
            continue
        render = candidate_function(by_name(mutant)) if mutant else render_case
        samples = min(DIAGNOSIS_SAMPLES, case_samples) if case.monte_carlo else None
        while True:
            try:
                image = render(case, samples=samples, **kwargs)
                if case.monte_carlo:
                    if samples not in correct:
                        correct[samples] = render_case(case, samples=samples)
                    image = reference + (image - correct[samples])
            except Exception as error:   # no GL context: say so, keep the verdict
                return [f"(rendering diagnosis skipped: {type(error).__name__}: {error})"]
            share = judge(case, image)
            if share < MATCH_FACTOR * reference_fail_share:
                return [message.format(fault=share, ref=reference_fail_share)]
            if not case.monte_carlo or share >= reference_fail_share or samples >= case_samples:
                break
            samples = min(2 * samples, case_samples)
    return []
