"""Shading of hit points: the frame, punctual lights, and the environment Monte Carlo estimator.

Frame (spec eq. (1), DESIGN §3)
-------------------------------
N and T interpolated and normalized, T made orthogonal to N, B = cross(N, T) · w. On the back
face of a double-sided material all three axes are negated (N, T and B; as the Khronos glTF
Sample Viewer does): the surface seen from behind is the same micro-geometry, so its normals
are the front's negated. The core normalTexture then tilts N (glTF 2.0 §3.9.3), T is made
orthogonal to the new N and B recomputed. Under the conformant ``mdf`` technique the scratch
map never tilts this frame; it enters only through D' (spec eq. (29)).

Punctual lights: L_o = Σ f(l, v) · E · NoL (spec eq. (17)); no shadows.

Environment: L_o = ∫ f(l, v) L_env(l) NoL dω_l (times occlusion), estimated with multiple
importance sampling (Veach 1997 §9.2, power heuristic β = 2) of up to three strategies, one
direction each per Monte Carlo sample:

- ``lobe``: the (deformed) microfacet distribution. h' from
  :func:`~burnish.conformance.model.sampling.sample_deformed` (spec eq. (37)),
  l = reflect(v, h') = 2 (v·h') h' − v, pdf_l = pdf_h / (4 v·h'). Under ``smooth`` the forward
  warp's samples do not have the density of the normative D(A(h)), which is fine: the
  integrand uses the normative D' and the pdf is the forward one (DESIGN §4). At other
  strategies' directions the lobe's pdf comes from
  :func:`~burnish.conformance.model.sampling.pdf_deformed` (exact inverse warp).
- ``env``: the environment's texel distribution (:mod:`.environment`), where it pays (a map
  with a bright region; not a uniform one, see ``SAMPLING_MIN_PEAK`` there).
- ``cosine``: cosine-weighted directions about the normal of NoL (N, or ñ under the naive
  ``normal-map`` technique), for the diffuse term, when any point of the batch has metallic < 1.

Each sample's value is the sum of the strategies' weighted contributions; the estimate is the
mean over K samples. Its variance comes from the spread of the means of the R independent
replicates the K samples form (:mod:`.sequences`: randomized quasi-Monte Carlo); beside it, the
variance a plain Monte Carlo estimator (independent samples, the same strategies and weights)
would have at K samples, the samples' own variance over K, is what ``conform check`` allows a
candidate's noise (conformance/README.md, "Tolerances").
There is no visibility: geometry does not shadow the environment (the GL viewer has none).
"""

from __future__ import annotations

import numpy as np

from burnish.conformance.model.brdf import HALF_VECTOR_MIN2, TECHNIQUES, brdf
from burnish.conformance.model.frame import shading_frame as model_frame
from burnish.conformance.model.sampling import Sampler, pdf_deformed, sample_deformed

from .lights import light_irradiance
from .sequences import replicate_variance

#: MIS strategies in the order their random numbers are laid out.
STRATEGIES = ("lobe", "env", "cosine")
#: Power of Veach's power heuristic (β = 2 is his recommendation, 1997 §9.2.4).
POWER = 2.0


# ------------------------------------------------------------------ frame


def shading_frame(surface, front, normal_ts=None):
    """World (T, B, N), each (n, 3), at hit points: the model's frame of spec §3.1, eq. (2).

    surface : geometry.SurfaceSample; front : (n,) bool, the ray hit the front face;
    normal_ts : (n, 3) tangent-space normal of the core normalTexture, or None.
    """
    return model_frame(surface.normal, surface.tangent, surface.sign, front, normal_ts)


def to_tangent(vec, frame):
    """World vectors (n, ..., 3) → the tangent frame of each point (frame: T, B, N each (n, 3))."""
    t, b, n = (a.reshape(a.shape[:1] + (1,) * (vec.ndim - 2) + (3,)) for a in frame)
    return np.stack((np.sum(vec * t, -1), np.sum(vec * b, -1), np.sum(vec * n, -1)), axis=-1)


def to_world(vec, frame):
    """Tangent-frame vectors (n, ..., 3) → world."""
    t, b, n = (a.reshape(a.shape[:1] + (1,) * (vec.ndim - 2) + (3,)) for a in frame)
    return vec[..., 0:1] * t + vec[..., 1:2] * b + vec[..., 2:3] * n


def _unit(v):
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(length > 0.0, length, 1.0)


def tilted_normal(delta):
    """ñ = (Δx, Δy, √(1 − |Δ|²)) of the naive baseline (spec eq. (42)), (..., 3)."""
    z = np.sqrt(np.clip(1.0 - np.sum(delta * delta, axis=-1), 0.0, 1.0))
    return np.concatenate((delta, z[..., None]), axis=-1)


def shading_cosine(l, delta, technique):
    """NoL of spec eq. (17): l.z, or l·ñ under the non-conformant ``normal-map`` technique."""
    if technique == "normal-map":
        return np.sum(l * tilted_normal(delta), axis=-1)
    return l[..., 2]


# -------------------------------------------------------------- punctual


def punctual_radiance(lights, position, frame, v, material, delta, technique):
    """Σ over lights of f(l, v) E NoL, (n, 3). v : (n, 3) tangent-frame unit view directions."""
    total = np.zeros((len(position), 3))
    for light in lights:
        irradiance, to_light = light_irradiance(light, position)
        l = to_tangent(to_light, frame)[:, None, :]
        f = brdf(l, v[:, None, :], material, delta[:, None, :], technique)[:, 0]
        cosine = np.maximum(shading_cosine(l, delta[:, None, :], technique)[:, 0], 0.0)
        total += f * irradiance * cosine[:, None]
    return total


# ---------------------------------------------------------- environment


class Lobe:
    """The specular lobe's sampler for one batch of points, in each point's tangent frame."""

    def __init__(self, material, delta, technique):
        self.sampler = Sampler(material)
        self.delta = delta[:, None, :]                                  # (n, 1, 2)
        self.technique = technique
        self.mode = material.deformation if technique == "mdf" else "none"
        if technique == "normal-map":
            self.tilt = _tilted_frame(delta)                            # (n, 1, 3) each

    def sample(self, u):
        """Half vectors (n, K, 3) and their pdf per solid angle (n, K)."""
        if self.technique == "normal-map":
            h = self.sampler.sample(u)
            return _from_frame(h, self.tilt), self.sampler.pdf(h)
        return sample_deformed(u, self.sampler, self.delta, self.mode)

    def pdf(self, h):
        """pdf per solid angle of :meth:`sample` at half vectors h (n, K, 3)."""
        if self.technique == "normal-map":
            return self.sampler.pdf(_into_frame(h, self.tilt))
        pdf = pdf_deformed(h, self.sampler, self.delta, self.mode)
        # Within ~1e-4 of the rim the smooth inverse rounds |p| to 1, where J = ∞ and z(p) = 0
        # make pdf_deformed 0/0; the density there is 0 (D vanishes at the horizon).
        return np.where(np.isfinite(pdf), pdf, 0.0)


def _tilted_frame(delta):
    """Orthonormal (T̃, B̃, ñ) about the tilted normal: T̃ = the tangent made orthogonal to ñ."""
    n = tilted_normal(delta)
    t = np.zeros_like(n)
    t[..., 0] = 1.0
    t = _unit(t - n[..., :1] * n)          # |Δ| ≤ 0.99 keeps it nonzero
    return t[:, None], np.cross(n, t)[:, None], n[:, None]


def _from_frame(h, frame):
    t, b, n = frame
    return h[..., :1] * t + h[..., 1:2] * b + h[..., 2:3] * n


def _into_frame(h, frame):
    t, b, n = frame
    return np.stack((np.sum(h * t, -1), np.sum(h * b, -1), np.sum(h * n, -1)), axis=-1)


def environment_radiance(env, frame, v, material, delta, technique, u, strategies):
    """Monte Carlo estimate of the environment term (see the module docstring).

    Parameters
    ----------
    env : environment.EnvironmentMap
    frame : (T, B, N) world, each (n, 3)
    v : (n, 3) tangent-frame unit view directions
    material : FieldMaterial for the n points
    delta : (n, 2) clamped Δ
    technique : one of TECHNIQUES
    u : (n, K, len(STRATEGIES), 2) uniform random numbers in [0, 1), K samples in independent
        replicates as :func:`.sequences.replicated_uniforms` lays them out
    strategies : the subset of :data:`STRATEGIES` to use

    Returns
    -------
    mean, variance, plain_variance : (n, 3) float64, the estimate, the variance of that estimate
        (from the replicates), and the variance of a plain Monte Carlo estimate at K samples
    """
    if technique not in TECHNIQUES:
        raise ValueError(f"technique {technique!r} is not one of {TECHNIQUES}")
    samples = u.shape[1]
    lobe = Lobe(material, delta, technique)
    vk = np.broadcast_to(v[:, None, :], u.shape[:2] + (3,))
    dk = delta[:, None, :]

    def pdf_lobe(l):
        half = l + vk
        h = _unit(half)
        voh = np.sum(vk * h, axis=-1)
        ok = (voh > 0.0) & (np.sum(half * half, axis=-1) > HALF_VECTOR_MIN2)   # l = −v: no half vector
        return np.where(ok, lobe.pdf(h) / (4.0 * np.where(ok, voh, 1.0)), 0.0)

    def pdf_env(l):
        return env.pdf(to_world(l, frame))

    def pdf_cosine(l):
        return np.maximum(shading_cosine(l, dk, technique), 0.0) / np.pi

    pdfs = {"lobe": pdf_lobe, "env": pdf_env, "cosine": pdf_cosine}
    total = np.zeros(u.shape[:2] + (3,))
    for index, name in enumerate(STRATEGIES):
        if name not in strategies:
            continue
        ui = u[:, :, index, :]
        if name == "lobe":
            h, pdf_h = lobe.sample(ui)
            voh = np.sum(vk * h, axis=-1)
            ok = (pdf_h > 0.0) & (voh > 0.0) & np.all(np.isfinite(h), axis=-1)
            h, voh = np.where(ok[..., None], h, 0.0), np.where(ok, voh, 0.0)   # lost samples: l = −v, weight 0
            l = 2.0 * voh[..., None] * h - vk
            pdf_self = np.where(ok, pdf_h / (4.0 * np.where(ok, voh, 1.0)), 0.0)
        elif name == "env":
            d, pdf_self = env.sample(ui)
            l = to_tangent(d, frame)
        else:
            l, pdf_self = _cosine_hemisphere(ui)
            if technique == "normal-map":           # about ñ, the normal its NoL uses
                l = _from_frame(l, lobe.tilt)
        weight = np.ones_like(pdf_self)
        for other in strategies:
            if other != name:
                ratio = pdfs[other](l) / np.where(pdf_self > 0.0, pdf_self, 1.0)
                weight = weight + ratio ** POWER
        weight = 1.0 / weight
        f = brdf(l, vk, material, dk, technique)
        cosine = np.maximum(shading_cosine(l, dk, technique), 0.0)
        radiance = env.radiance(to_world(l, frame))
        scale = np.where(pdf_self > 0.0, weight * cosine / np.where(pdf_self > 0.0, pdf_self, 1.0), 0.0)
        total += f * radiance * scale[..., None]
    mean = total.mean(axis=1)
    if samples < 2:
        return mean, np.zeros_like(mean), np.zeros_like(mean)
    return mean, replicate_variance(total), total.var(axis=1, ddof=1) / samples


def _cosine_hemisphere(u):
    """Cosine-weighted directions about +z (Malley's method: a uniform disk point lifted), pdf z/π."""
    r = np.sqrt(u[..., 0])
    phi = 2.0 * np.pi * u[..., 1]
    x, y = r * np.cos(phi), r * np.sin(phi)
    z = np.sqrt(np.clip(1.0 - u[..., 0], 0.0, 1.0))
    return np.stack((x, y, z), axis=-1), z / np.pi
