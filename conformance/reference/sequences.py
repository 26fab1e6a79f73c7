"""The environment estimator's random numbers: randomized quasi-Monte Carlo in independent replicates.

Each sub-pixel ray's K samples (one 2-D point per MIS strategy and sample, :data:`DIMENSIONS`
coordinates in all) are R = :data:`REPLICATES` independent point sets of M = K / R points. A set
is the first M points of Sobol's sequence in :data:`DIMENSIONS` dimensions (Sobol 1967; the
direction numbers of Joe & Kuo 2008, "Constructing Sobol sequences with better two-dimensional
projections", their table's first dimensions), each coordinate XOR-ed with its own uniform 32-bit
word (a random digital shift, L'Ecuyer & Lemieux 2002): every point is uniform on [0, 1)^d, so the
estimate stays unbiased, and the points of a set keep the net's stratification, so smooth parts
of the integrand (a sky, a broad lobe, the share of samples that land on a sun) are integrated
far better than by independent points.

Replicates are independent, so the variance of the estimate comes from the spread of their R
means (Owen 2013, "Monte Carlo theory, methods and examples", §17: randomized QMC), not from the
samples' spread, which would ignore the stratification (and overstate it). Measured on
hard-grazing-camera-outdoor-env-only at 1024 samples per pixel against a 8192-sample render: RMS
error 0.0148 (independent points) → 0.0062; on fig13-as-object-studio (88 × 40) 0.057 → 0.012.
"""

from __future__ import annotations

import numpy as np

#: Independent replicates per sub-pixel ray: R − 1 = 7 degrees of freedom per ray for the
#: variance, 28 per pixel at 2 × 2 rays.
REPLICATES = 8
#: Coordinates per sample: two per MIS strategy (shading.STRATEGIES: lobe, env, cosine).
DIMENSIONS = 6
BITS = 32

#: Joe & Kuo's (degree s, coefficients a, initial m_1..m_s) for dimensions 2..6; dimension 1 is
#: van der Corput's radical inverse.
_JOE_KUO = ((1, 0, (1,)), (2, 1, (1, 3)), (3, 1, (1, 3, 1)), (3, 2, (1, 1, 1)), (4, 1, (1, 1, 3, 3)))


def direction_numbers(dimensions: int = DIMENSIONS) -> np.ndarray:
    """(dimensions, BITS) uint64: V[j, k], the k-th direction number of dimension j, scaled by 2^32."""
    if not 1 <= dimensions <= 1 + len(_JOE_KUO):
        raise ValueError(f"dimensions must be 1..{1 + len(_JOE_KUO)}, not {dimensions}")
    table = np.zeros((dimensions, BITS), np.uint64)
    table[0] = [1 << (BITS - 1 - k) for k in range(BITS)]
    for j, (s, a, m) in enumerate(_JOE_KUO[:dimensions - 1], start=1):
        v = [m[k] << (BITS - 1 - k) for k in range(s)]
        for k in range(s, BITS):
            value = v[k - s] ^ (v[k - s] >> s)
            for i in range(1, s):
                if (a >> (s - 1 - i)) & 1:
                    value ^= v[k - i]
            v.append(value)
        table[j] = v
    return table


def sobol_points(count: int, dimensions: int = DIMENSIONS) -> np.ndarray:
    """(count, dimensions) uint64: the first ``count`` points of Sobol's sequence, as 32-bit words."""
    index = np.arange(count, dtype=np.uint64)
    table = direction_numbers(dimensions)
    points = np.zeros((count, dimensions), np.uint64)
    for k in range(BITS):
        bit = (index >> np.uint64(k)) & np.uint64(1)
        if not bit.any():
            break
        points ^= bit[:, None] * table[None, :, k]
    return points


def samples_per_ray(requested: int) -> int:
    """K for a request of ``requested`` samples per ray: at least 2, rounded up to a multiple of
    :data:`REPLICATES` from 2R on, else to an even count (so that :func:`replicates_for` holds)."""
    k = max(2, int(requested))
    if k >= 2 * REPLICATES:
        return -(-k // REPLICATES) * REPLICATES
    return k + k % 2


def replicates_for(samples: int) -> int:
    """R for K samples per ray: :data:`REPLICATES` where K allows it (K ≥ 2R), else 2 (K ≥ 2)."""
    if samples >= 2 * REPLICATES and samples % REPLICATES == 0:
        return REPLICATES
    if samples >= 2 and samples % 2 == 0:
        return 2
    raise ValueError(f"samples per ray must be even and at least 2, not {samples}")


def replicated_uniforms(rng: np.random.Generator, rays: int, samples: int, dimensions: int = DIMENSIONS):
    """(rays, samples, dimensions) float64 in [0, 1): per ray, R digitally shifted Sobol' sets of
    M = samples / R points, laid out replicate after replicate (samples [r·M, (r+1)·M) are set r)."""
    r = replicates_for(samples)
    m = samples // r
    base = sobol_points(m, dimensions)                                        # (M, d)
    shift = rng.integers(0, 1 << BITS, size=(rays, r, 1, dimensions), dtype=np.uint64)
    words = base[None, None] ^ shift                                          # (rays, R, M, d)
    return (words.astype(np.float64) * (1.0 / (1 << BITS))).reshape(rays, samples, dimensions)


def replicate_variance(values: np.ndarray) -> np.ndarray:
    """The variance of the mean over axis 1 of (n, K, ...) values laid out as :func:`replicated_uniforms`
    lays out its points: the sample variance of the R replicate means, over R."""
    n, samples = values.shape[:2]
    r = replicates_for(samples)
    means = values.reshape((n, r, samples // r) + values.shape[2:]).mean(axis=2)
    return means.var(axis=1, ddof=1) / r
