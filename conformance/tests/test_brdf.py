"""The full BRDF (spec eq. (11)–(17)): each distribution's published form, reciprocity,
Fresnel limits, the diffuse part, the core metallic-roughness BRDF, the three
techniques, and the hard cases (l = -v, below the horizon, grazing view)."""

import math

import numpy as np
import pytest

from burnish.conformance.model.brdf import (Material, brdf, brdf_core, f_diffuse, f_schlick,
                                            ggx_alphas)

from .conftest import disk_points, lift


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


L = unit([0.3, 0.2, 0.9])
V = unit([-0.2, 0.1, 0.95])


def test_ashikhmin_shirley_matches_published_formula():
    """AS 2000 eq. 4: ρ_s = sqrt((ex+1)(ey+1))/(8π) · NoH^ε / (VoH max(NoL, NoV)) · F."""
    ex, ey = 10.0, 100.0
    m = Material("ashikhmin-shirley", (ex, ey), 0.0, "none", False, (1.0, 1.0, 1.0), 1.0)
    h = unit(L + V)
    phi = math.atan2(h[1], h[0])
    eps = ex * math.cos(phi) ** 2 + ey * math.sin(phi) ** 2
    want = math.sqrt((ex + 1) * (ey + 1)) / (8 * math.pi) * h[2] ** eps / (V @ h * max(L[2], V[2]))
    np.testing.assert_allclose(brdf(L, V, m), [want] * 3, rtol=1e-12)   # F0 = 1: F = 1


def test_ward_matches_published_formula():
    """Ward 1992 eq. 5b: ρ_s exp(-tan²θ_h (cos²φ/αx² + sin²φ/αy²)) / (4π αx αy sqrt(NoL NoV))."""
    ax, ay = 0.3, 0.1
    m = Material("ward", (ax, ay), 0.0, "none", False, (1.0, 1.0, 1.0), 1.0)
    h = unit(L + V)
    tan2 = (h[0] ** 2 + h[1] ** 2) / h[2] ** 2
    cos2 = h[0] ** 2 / (h[0] ** 2 + h[1] ** 2)
    want = math.exp(-tan2 * (cos2 / ax**2 + (1 - cos2) / ay**2)) / (4 * math.pi * ax * ay * math.sqrt(L[2] * V[2]))
    np.testing.assert_allclose(brdf(L, V, m), [want] * 3, rtol=1e-12)


def test_core_brdf_matches_gltf_appendix_b():
    base, metallic, roughness = np.array([0.8, 0.5, 0.2]), 0.3, 0.6
    h = unit(L + V)
    a2 = roughness**4
    noh, nol, nov, voh = h[2], L[2], V[2], V @ h
    d = a2 / (math.pi * (noh**2 * (a2 - 1) + 1) ** 2)
    vis = 0.5 / (nol * math.sqrt(nov**2 * (1 - a2) + a2) + nov * math.sqrt(nol**2 * (1 - a2) + a2))
    f_metal = base + (1 - base) * (1 - voh) ** 5
    f_diel = 0.04 + 0.96 * (1 - voh) ** 5
    metal = f_metal * d * vis
    dielectric = (1 - f_diel) * base / math.pi + f_diel * d * vis
    want = (1 - metallic) * dielectric + metallic * metal
    np.testing.assert_allclose(brdf_core(L, V, base, metallic, roughness), want, rtol=1e-12)


def test_ggx_alphas_follow_khr_materials_anisotropy():
    assert ggx_alphas(0.5, 0.0) == (0.25, 0.25)
    at, ab = ggx_alphas(0.5, 0.8)
    assert ab == 0.25 and at == pytest.approx(0.25 + (1 - 0.25) * 0.64)


def test_fresnel_limits():
    f0 = np.array([0.9, 0.6, 0.3])
    np.testing.assert_allclose(f_schlick(f0, 1.0), f0)
    np.testing.assert_allclose(f_schlick(f0, 0.0), [1.0, 1.0, 1.0])
    np.testing.assert_allclose(f_diffuse(f0, 1.0, 0.5), 0.0)


@pytest.mark.parametrize("distribution,params", [("ashikhmin-shirley", (10.0, 100.0)), ("ward", (0.3, 0.1)),
                                                 ("ggx", (0.3, 0.1))])
@pytest.mark.parametrize("mode", ["none", "linear", "smooth"])
def test_reciprocity(distribution, params, mode, rng):
    """h, VoH and every V term are symmetric in l and v, so the deformed BRDF is reciprocal."""
    m = Material(distribution, params, 0.4, mode, True, (0.9, 0.5, 0.2), 0.5)
    l = lift(disk_points(rng, 500, 0.98))
    v = lift(disk_points(rng, 500, 0.98))
    delta = np.array([0.3, -0.2])
    np.testing.assert_allclose(brdf(l, v, m, delta), brdf(v, l, m, delta), rtol=1e-12, atol=1e-300)


def test_techniques():
    m = Material("ashikhmin-shirley", (10.0, 100.0), 0.3, "smooth", False, (0.9, 0.6, 0.3), 1.0)
    delta = np.array([0.2, -0.1])
    mdf, naive, none = (brdf(L, V, m, delta, t) for t in ("mdf", "normal-map", "none"))
    assert not np.allclose(mdf, naive) and not np.allclose(mdf, none)
    np.testing.assert_allclose(brdf(L, V, m, (0.0, 0.0), "normal-map"), none, rtol=1e-12)
    np.testing.assert_allclose(brdf(L, V, m, (0.0, 0.0), "mdf"), none, rtol=1e-12)
    with pytest.raises(ValueError, match="technique"):
        brdf(L, V, m, delta, "bump")


def test_hard_cases_are_zero_or_finite(no_warnings):
    m = Material("ashikhmin-shirley", (1e5, 0.0), 0.0, "smooth", True)
    v = unit([0.3, 0.0, 1e-4])                          # grazing view
    l = np.array([[-0.3, 0.0, -1e-4], [0.0, 0.0, -1.0], L, unit([0.1, 0.1, 1e-5])])
    l[0] = -v                                            # l = -v: half vector undefined
    f = brdf(l, v, m, np.array([0.99, 0.0]) * 0.99)
    assert np.isfinite(f).all()
    assert (f[0] == 0).all() and (f[1] == 0).all()


def test_fallback_roughness_eq29():
    from burnish.conformance.model.brdf import fallback_roughness

    # the spec's example: e = (1000, 20) → α = (0.0447, 0.3015) → (α_x α_y)^{1/4} = 0.341
    assert fallback_roughness("ashikhmin-shirley", (1000, 20)) == pytest.approx(0.3407, abs=1e-4)
    assert fallback_roughness("ward", ward_roughness=(0.09, 0.01)) == pytest.approx(0.03 ** 0.5)
    assert fallback_roughness("ggx", core_roughness=0.7) == 0.7
    with pytest.raises(ValueError, match="core_roughness"):
        fallback_roughness("ggx")
