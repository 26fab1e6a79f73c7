"""The complete BRDF of a material with the extension; spec §3.3, eq. (11)–(17).

All vectors are in the shading tangent frame (T, B, N) of spec eq. (1): x along the
tangent, y along the bitangent, z along the (core-normal-mapped) normal. The
scratch perturbation Δ enters only through D' (spec eq. (29)); the shading frame is
never tilted by it, except in the non-conformant ``"normal-map"`` technique that
reproduces the paper's naive baseline.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import numpy as np

from ._common import as_real, quiet, rotate2
from .distributions import ALPHA_MIN, d_ashikhmin_shirley, d_ggx, d_tilted, d_ward, floor_widths
from .warp import MODES, d_deformed

DISTRIBUTIONS = ("ashikhmin-shirley", "ward", "ggx")
TECHNIQUES = ("mdf", "normal-map", "none")

#: Half-vector guard of DESIGN §5: below this |l + v|² the half vector is undefined
#: (l = -v) and the BRDF is 0.
HALF_VECTOR_MIN2 = 1e-12

#: Dielectric F0 of glTF core (IOR 1.5).
F0_DIELECTRIC = 0.04



@quiet
def ggx_alphas(roughness, anisotropy_strength=0.0):
    """α_t, α_b of KHR_materials_anisotropy: α = r², α_t = mix(α, 1, s²), α_b = α; spec eq. (9)."""
    alpha = float(roughness) ** 2
    s2 = float(anisotropy_strength) ** 2
    return alpha + (1.0 - alpha) * s2, alpha


@dataclass(frozen=True)
class Material:
    """The inputs of the model for one shading point.

    ``params`` holds (e_x, e_y) for Ashikhmin–Shirley, (α_x, α_y) for Ward and
    (α_t, α_b) for GGX (see :func:`ggx_alphas`). ``rotation`` is the anisotropy
    rotation θ in radians (the extension's ``rotation`` for AS and Ward, the
    KHR_materials_anisotropy rotation for GGX).
    """

    distribution: str = "ashikhmin-shirley"
    params: tuple[float, float] = (100.0, 100.0)
    rotation: float = 0.0
    deformation: str = "smooth"
    energy_conserving: bool = False
    base_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    metallic: float = 1.0
    _d: object = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if self.distribution not in DISTRIBUTIONS:
            raise ValueError(f"distribution {self.distribution!r} is not one of {DISTRIBUTIONS}")
        if self.deformation not in MODES:
            raise ValueError(f"deformation {self.deformation!r} is not one of {MODES}")
        function = {"ashikhmin-shirley": d_ashikhmin_shirley, "ward": d_ward, "ggx": d_ggx}
        a, b = (float(x) for x in self.params)
        if self.distribution != "ashikhmin-shirley":
            a, b = max(a, ALPHA_MIN), max(b, ALPHA_MIN)
            object.__setattr__(self, "params", (a, b))
        d = function[self.distribution]
        object.__setattr__(self, "_d", lambda p: d(p, a, b))

    def d(self, p):
        """D at a disk point p (..., 2) in the anisotropy frame."""
        return self._d(p)


def fallback_roughness(distribution, exponents=(100.0, 100.0), ward_roughness=(0.2, 0.2), core_roughness=None):
    """roughnessFactor of the core pbrMetallicRoughness fallback an exporter writes; spec eq. (40).

    Ashikhmin–Shirley: α_i = sqrt(2/(e_i + 2)) (Walter et al. 2007, Phong ↔ Beckmann); Ward: α_i as
    given; roughness = (α_x α_y)^{1/4} (glTF's α = roughness², the geometric mean of the two
    widths). GGX takes its roughness from the core material, so it is the core roughness itself.
    """
    if distribution == "ggx":
        if core_roughness is None:
            raise ValueError("a ggx material takes its roughness from the core material: pass core_roughness")
        return float(core_roughness)
    if distribution == "ward":
        ax, ay = (float(a) for a in ward_roughness)
    else:
        ax, ay = (float(np.sqrt(2.0 / (float(e) + 2.0))) for e in exponents)
    return float((ax * ay) ** 0.25)


@quiet
def f_schlick(f0, voh):
    """Schlick's Fresnel F = F0 + (1 - F0)(1 - VoH)⁵; spec eq. (11).

    f0 : (3,) or (..., 3) float64; voh : (...) float64 in [0, 1]. Returns (..., 3).
    """
    f0, voh = as_real(f0, voh)
    weight = (1.0 - np.clip(voh, 0.0, 1.0)) ** 5
    return f0 + (1.0 - f0) * weight[..., None]


@quiet
def v_ashikhmin_shirley(nol, nov, voh):
    """V_AS = 1 / (4 VoH max(NoL, NoV)); Ashikhmin & Shirley 2000 eq. 4, spec eq. (13)."""
    nol, nov, voh = as_real(nol, nov, voh)
    return 1.0 / (4.0 * voh * np.maximum(nol, nov))


@quiet
def v_ward(nol, nov, noh):
    """V_Ward = NoH⁴ / (4 sqrt(NoL NoV)); Ward 1992 eq. 5b with spec eq. (7), spec eq. (14)."""
    nol, nov, noh = as_real(nol, nov, noh)
    return noh**4 / (4.0 * np.sqrt(nol * nov))


@quiet
def v_ggx(l_a, v_a, at, ab):
    """Height-correlated anisotropic Smith V for GGX; Heitz 2014, spec eq. (15).

    V = 1 / (2 (NoL |(α_t ToV, α_b BoV, NoV)| + NoV |(α_t ToL, α_b BoL, NoL)|)).

    l_a, v_a : (..., 3) float64 in the anisotropy frame (x along the anisotropy direction).
    at, ab : widths, raised to ``ALPHA_MIN`` first (spec §3.2).
    """
    l_a, v_a = as_real(l_a, v_a)
    at, ab = floor_widths(at, ab)                  # spec §3.2, smallest widths
    lam_v = np.sqrt((at * v_a[..., 0]) ** 2 + (ab * v_a[..., 1]) ** 2 + v_a[..., 2] ** 2)
    lam_l = np.sqrt((at * l_a[..., 0]) ** 2 + (ab * l_a[..., 1]) ** 2 + l_a[..., 2] ** 2)
    return 0.5 / (l_a[..., 2] * lam_v + v_a[..., 2] * lam_l)


@quiet
def f_diffuse(base_color, metallic, voh):
    """(1 - metallic)(1 - F_dielectric) baseColor / π; glTF 2.0 appendix B, spec eq. (16)."""
    base_color = as_real(base_color)
    f_dielectric = F0_DIELECTRIC + (1.0 - F0_DIELECTRIC) * (1.0 - np.clip(voh, 0.0, 1.0)) ** 5
    return (1.0 - metallic) * (1.0 - f_dielectric)[..., None] * base_color / np.pi


def _to_anisotropy_frame(vec, rotation):
    """Rotate the x, y components of (..., 3) tangent-frame vectors by -θ (spec eq. (3))."""
    return np.concatenate((rotate2(vec[..., :2], -rotation), vec[..., 2:]), axis=-1)


def _tilted_frame(delta):
    """Orthonormal frame (T̃, B̃, ñ) of the naive baseline: ñ = (Δx, Δy, sqrt(1 - |Δ|²)), spec eq. (42)."""
    dx, dy = delta[..., 0], delta[..., 1]
    n = np.stack((dx, dy, np.sqrt(np.clip(1.0 - dx * dx - dy * dy, 0.0, 1.0))), axis=-1)
    t = np.zeros_like(n)
    t[..., 0] = 1.0
    t = t - n[..., :1] * n  # Gram–Schmidt of the x axis against ñ (|Δ| ≤ 0.99 keeps it nonzero)
    t = t / np.linalg.norm(t, axis=-1, keepdims=True)
    b = np.cross(n, t)
    return t, b, n


@quiet
def brdf(l, v, material, delta=(0.0, 0.0), technique="mdf"):
    """f(l, v) = f_d + F · D' · V of spec eq. (12)–(17), per RGB channel.

    Parameters
    ----------
    l, v : (..., 3) float64
        Unit light and view directions in the tangent frame (T, B, N).
    material : Material
    delta : (..., 2) float64
        Clamped scratch perturbation Δ in the tangent frame (spec eq. (22)).
    technique : {"mdf", "normal-map", "none"}
        "mdf" is the spec; "normal-map" is the paper's naive baseline (eq. (42)),
        "none" ignores the scratch map. Only "mdf" is conformant.

    Returns
    -------
    (..., 3) float64
        0 where NoL ≤ 0, NoV ≤ 0 or |l + v|² ≤ 1e-12.
    """
    if technique not in TECHNIQUES:
        raise ValueError(f"technique {technique!r} is not one of {TECHNIQUES}")
    l, v, delta = as_real(l, v, delta)
    shape = np.broadcast_shapes(l.shape[:-1], v.shape[:-1], delta.shape[:-1])
    l, v = np.broadcast_to(l, shape + (3,)), np.broadcast_to(v, shape + (3,))
    delta = np.broadcast_to(delta, shape + (2,))
    if technique == "none":
        delta = np.zeros_like(delta)

    half = l + v
    half_len2 = np.sum(half * half, axis=-1)
    valid_half = half_len2 > HALF_VECTOR_MIN2
    h = half / np.sqrt(np.where(valid_half, half_len2, 1.0))[..., None]
    theta = material.rotation

    if technique == "normal-map":
        t_n, b_n, n_n = _tilted_frame(delta)
        to_tilted = lambda x: np.stack(  # noqa: E731 - a local change of basis
            (np.sum(x * t_n, -1), np.sum(x * b_n, -1), np.sum(x * n_n, -1)), axis=-1)
        l_f, v_f, h_f = to_tilted(l), to_tilted(v), to_tilted(h)
        d = d_tilted(_to_anisotropy_frame(h, theta), _to_anisotropy_frame(n_n, theta), material.d)
    else:
        l_f, v_f, h_f = l, v, h
        d = d_deformed(h, delta, material.d, material.deformation if technique == "mdf" else "none",
                       theta, material.energy_conserving)

    nol, nov, noh = l_f[..., 2], v_f[..., 2], h_f[..., 2]
    voh = np.sum(v * h, axis=-1)
    valid = valid_half & (nol > 0.0) & (nov > 0.0)

    if material.distribution == "ashikhmin-shirley":
        vis = v_ashikhmin_shirley(nol, nov, voh)
    elif material.distribution == "ward":
        vis = v_ward(nol, nov, noh)
    else:
        at, ab = material.params
        vis = v_ggx(_to_anisotropy_frame(l_f, theta), _to_anisotropy_frame(v_f, theta), at, ab)
    f0 = F0_DIELECTRIC + (as_real(material.base_color) - F0_DIELECTRIC) * material.metallic
    specular = f_schlick(f0, voh) * (d * vis)[..., None]
    diffuse = f_diffuse(material.base_color, material.metallic, voh)
    total = specular + diffuse
    return np.where(valid[..., None], total, 0.0)


@quiet
def brdf_core(l, v, base_color, metallic, roughness):
    """The core glTF metallic-roughness BRDF (isotropic GGX, glTF 2.0 appendix B).

    Equivalent to :func:`brdf` with distribution "ggx", α_t = α_b = roughness² and no
    scratch map. Shapes as in :func:`brdf`.
    """
    at, ab = ggx_alphas(roughness, 0.0)
    material = Material("ggx", (at, ab), 0.0, "none", False, tuple(base_color), float(metallic))
    return brdf(l, v, material, (0.0, 0.0), "none")
