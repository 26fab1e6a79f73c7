"""The far-field model of the scratch map (spec §4.10), float64 numpy: an optional rendering
technique, not part of the normative model.

A minified scratch map puts many texels under one pixel. The normative pixel is the footprint
average of D(T⁻¹(h; Δ)) over the Δ of those texels; mipmapping the encoded normals instead averages
Δ towards 0 and the scratches vanish. The far-field model keeps the first and second moments of Δ
per mip level (:mod:`.moments`, as LEAN mapping keeps those of normal slopes) and evaluates the
expectation E_Δ[D(T⁻¹(h; Δ))] for Δ ~ N(μ, Σ) in closed form (:mod:`.lobe`): the distribution of
the same family, widened by Σ (Toksvig's idea, exact for Gaussian lobes), then shifted by μ through
the spec's own warp, so that Σ = 0 is exactly the per-texel deformation. A real map is mostly flat,
so the footprint is split first (:func:`.moments.mixture_moments`, spec eq. (F11)–(F13)): its flat
core (|Δ| ≤ FLAT_DELTA) keeps the material's own lobe, only the rest is widened
(:func:`.lobe.d_far_field_mixture`). A scratch's Δ lies across it, so the rest is a line with a thin
halo, not an ellipse: its covariance is split into the two, of the same mean and second moments
(:func:`.lobe.halo_split`, eq. (F14)), each widened on its own; the normative smooth unwarp loses
a lobe's mass with |Δ|, so the rest is scaled by what its Δ would lose (:func:`.lobe.warp_mass_ratio`, eq. (F15)).

This package lives apart from ``conformance/model`` on purpose: the stored references carry a
hash of that folder, and nothing here changes the normative pixel. The viewer's GLSL twin is
``viewer/shaders/farfield.glsl`` (same names: ``d_far_field`` ↔ ``D_FarField``).
"""

from .lobe import (HALO_WEIGHT, LINE_NARROWING, LOBE_PRECISION_SCALE, d_far_field, d_far_field_mixture,
                   far_field_lobe, far_field_scale, halo_split, lobe_precision, symmetric_eigen2, warp_mass_ratio)
from .moments import (FLAT_DELTA, covariance, delta_moments, footprint_statistics, mixture_moments, moment_mip_chain,
                      transform_mixture_moments, transform_moments)

__all__ = ["FLAT_DELTA", "HALO_WEIGHT", "LINE_NARROWING", "LOBE_PRECISION_SCALE", "covariance", "d_far_field",
           "d_far_field_mixture", "delta_moments", "far_field_lobe", "far_field_scale", "footprint_statistics",
           "halo_split", "lobe_precision", "mixture_moments", "moment_mip_chain", "symmetric_eigen2",
           "transform_mixture_moments", "transform_moments", "warp_mass_ratio"]
