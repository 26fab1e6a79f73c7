"""Small helpers shared by the reference-model modules (not part of the spec's API)."""

from __future__ import annotations

import functools

import numpy as np

def as_real(*arrays):
    """Convert inputs to float arrays: float32 stays float32, everything else is float64.

    The model is float64; float32 passes through only so that tests can run the very
    same functions in single precision (spec §6 asks for float32 bounds). Constants in
    the model are Python floats, which do not widen float32 arrays (NEP 50).
    """
    out = tuple(np.asarray(a) if np.asarray(a).dtype == np.float32 else np.asarray(a, dtype=np.float64)
                for a in arrays)
    return out if len(out) > 1 else out[0]


def dot2(a, b):
    """Dot product over the last axis of two (..., 2) arrays."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def norm2(a):
    """Squared length over the last axis of a (..., 2) array."""
    return a[..., 0] * a[..., 0] + a[..., 1] * a[..., 1]


def rotate2(p, angle):
    """Rotate (..., 2) points counter-clockwise by ``angle`` radians (spec eq. (3))."""
    c, s = np.cos(angle), np.sin(angle)
    x, y = p[..., 0], p[..., 1]
    return np.stack((c * x - s * y, s * x + c * y), axis=-1)


def quiet(function):
    """Run a model function with numpy's floating-point warnings off.

    Every public function handles non-finite and out-of-domain input explicitly
    (NaN propagates, points past the rim give 0, guards have reasons beside them), so
    intermediate infinities are expected and a warning would only be noise.
    """
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with np.errstate(all="ignore"):
            return function(*args, **kwargs)
    return wrapper
