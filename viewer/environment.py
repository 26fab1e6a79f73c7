"""Environment lighting data: the equirect map on the GPU (with mipmaps) and its SH9 irradiance.

Files are read by the scene loader (:func:`burnish.scene.environment.load_environment`).

Orientation (the scene model's, burnish/scene/model.py): the map is rotated by ``rotation``
radians about +Y, right-handed (+Z turns toward +X): a feature at direction e of the map appears
in world direction R_y(rotation) e. A world direction d is therefore looked up at
e = R_y(−rotation) d, u = 0.5 + atan2(e.x, −e.z)/2π, v = acos(e.y)/π, with row 0 of the image at
v = 0 (the zenith); u = 0.5, the image centre, looks down −Z. The CPU reference renderer must
use the same mapping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnish.scene.model import Environment

#: SH9 projection runs on a copy at most this wide (box-averaged): irradiance is a low-pass
#: quantity, and 256 × 128 texels keep the projection under 10 ms.
SH_MAX_WIDTH = 256

#: Cosine-lobe convolution constants Â_l (Ramamoorthi & Hanrahan 2001, eq. 8): π, 2π/3, π/4.
_A_HAT = np.array([np.pi] + [2.0 * np.pi / 3.0] * 3 + [np.pi / 4.0] * 5)
#: Real SH normalization constants K for the basis b = (1, y, z, x, xy, yz, 3z² − 1, xz, x² − y²).
_K = np.array([0.282094791773878, 0.488602511902920, 0.488602511902920, 0.488602511902920,
               1.092548430592079, 1.092548430592079, 0.315391565252520, 1.092548430592079,
               0.546274215296040])


def equirect_directions(height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions (environment frame) at texel centres and their solid angles.

    Returns d : (H, W, 3) float64 and omega : (H, 1) float64 (2π/W · π/H · sin θ), so that
    ∑ omega over the image is 4π up to the midpoint rule's error.
    """
    v = (np.arange(height) + 0.5) / height
    u = (np.arange(width) + 0.5) / width
    theta = np.pi * v[:, None]
    phi = 2.0 * np.pi * (u[None, :] - 0.5)
    sin_t = np.sin(theta)
    # u = 0.5 + atan2(d.x, −d.z)/2π  ⇔  d.x = sin θ sin φ, d.z = −sin θ cos φ
    shape = (height, width)
    d = np.stack((sin_t * np.sin(phi), np.broadcast_to(np.cos(theta), shape),
                  -sin_t * np.cos(phi)), axis=-1)
    omega = (2.0 * np.pi / width) * (np.pi / height) * sin_t
    return d, omega


def sh_basis(d: np.ndarray) -> np.ndarray:
    """The unnormalized basis b(d) = (1, y, z, x, xy, yz, 3z² − 1, xz, x² − y²); (..., 9)."""
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    return np.stack((np.ones_like(x), y, z, x, x * y, y * z, 3.0 * z * z - 1.0, x * z,
                     x * x - y * y), axis=-1)


def _box_downsample(image: np.ndarray, max_width: int) -> np.ndarray:
    h, w = image.shape[:2]
    factor = 1
    while w // factor > max_width and h % (factor * 2) == 0 and w % (factor * 2) == 0:
        factor *= 2
    if factor == 1:
        return image
    return image.reshape(h // factor, factor, w // factor, factor, -1).mean(axis=(1, 3))


def irradiance_sh(image: np.ndarray) -> np.ndarray:
    """SH9 irradiance coefficients c (9, 3) of an equirect radiance image (H, W, 3).

    E(n) = ∑ c_i b_i(n) for a unit normal n in the environment frame, with the cosine
    convolution folded in: c_i = Â_l K_i² ∑ L(d) b_i(d) dω (Ramamoorthi & Hanrahan 2001).
    """
    small = _box_downsample(np.asarray(image, dtype=np.float64)[..., :3], SH_MAX_WIDTH)
    d, omega = equirect_directions(*small.shape[:2])
    basis = sh_basis(d)                                   # (H, W, 9)
    weighted = small * omega[..., None]                   # (H, W, 3)
    projection = np.einsum("hwi,hwc->ic", basis, weighted)
    return (_A_HAT * _K * _K)[:, None] * projection


@dataclass
class GpuEnvironment:
    """An environment uploaded for shading: the mipmapped map and the SH9 coefficients."""

    texture: object            # moderngl.Texture, RGBA32F
    size: tuple[int, int]
    max_lod: float
    sh: np.ndarray             # (9, 3) float32

    @classmethod
    def upload(cls, ctx, environment: Environment) -> "GpuEnvironment":
        import moderngl

        image = np.asarray(environment.image, dtype=np.float32)
        h, w = image.shape[:2]
        rgba = np.concatenate((image[..., :3], np.ones((h, w, 1), np.float32)), axis=-1)
        # Row 0 (the zenith) goes first, so texture t = 0 is v = 0 of the mapping.
        texture = ctx.texture((w, h), 4, np.ascontiguousarray(rgba).tobytes(), dtype="f4")
        texture.build_mipmaps()
        texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        texture.repeat_x = True    # u wraps around the horizon
        texture.repeat_y = False   # v clamps at the poles
        max_lod = float(np.floor(np.log2(max(w, h))))
        return cls(texture, (w, h), max_lod, irradiance_sh(image).astype(np.float32))

    def bind(self, program, unit: int, rotation: float, intensity: float) -> None:
        """Set the u_Environment_* uniforms that ``program`` uses."""
        self.texture.use(location=unit)
        values = {
            "u_Environment_map": unit,
            "u_Environment_size": (float(self.size[0]), float(self.size[1])),
            "u_Environment_maxLod": self.max_lod,
            "u_Environment_rotation": (float(np.cos(rotation)), float(np.sin(rotation))),
            "u_Environment_intensity": float(intensity),
        }
        for name, value in values.items():
            if name in program:
                program[name].value = value
        if "u_Environment_sh" in program:
            program["u_Environment_sh"].write(self.sh.tobytes())

    def release(self) -> None:
        self.texture.release()
