"""The offscreen renderer: a scene-model Scene drawn into an RGBA32F framebuffer with moderngl.

Every instance is drawn with the program of its material's define set (programs.py), lit by the
scene's KHR_lights_punctual lights and, optionally, an equirect environment (environment.py).
Output is linear radiance with alpha = coverage (1 on geometry, 0 on the background), row 0 at
the top. The same inputs give the same pixels: no time and no random state (the environment's
sample sets are fixed per pixel, shifted by a hash of the pixel's position: ibl.glsl).

Example
-------
>>> import moderngl
>>> from burnish.viewer.renderer import Renderer, RenderSettings
>>> ctx = moderngl.create_context(standalone=True, backend="egl")   # doctest: +SKIP
>>> image = Renderer(ctx, scene).render(view, RenderSettings(256, 256))  # doctest: +SKIP
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from burnish.scene.model import (REPEAT, Environment, Light, Material,
                                 Primitive, Scene, TextureRef)

from .camera import View
from .environment import GpuEnvironment
from .gpu_data import (GL_LINEAR, GL_LINEAR_MIPMAP_LINEAR, GL_NEAREST, MAX_LIGHTS,
                       VERTEX_ATTRIBUTES, VERTEX_FORMAT, light_uniforms, mat4_bytes, mirror_axes, texture_payload,
                       uv_transform, vertex_data)
from .programs import (MAX_FARFIELD_TAPS, SCRATCH_FILTERS, TECHNIQUES, ProgramCache, ShadingOptions,
                       default_farfield_taps, gouraud_defines, material_defines)

#: Largest supersampling factor: 8× of a 2048² image is already 16384², llvmpipe's limit.
MAX_SUPERSAMPLE = 8
#: Texture unit of the environment map; material textures take the units after it.
ENVIRONMENT_UNIT = 0
#: The default environment setting (RenderSettings.samples, .ibl_sampling, .lod_bias), chosen from
#: the Pareto front of `burnish bench tradeoff` (README, "Speed against error"): multiple
#: importance sampling of lobe and map (power heuristic, 3/4 of the samples from the lobe) with
#: 256 samples, whose error against the viewer's own 4096-sample image on the trade-off scenes
#: (FLIP 0.004-0.012) is that of the former default (balance heuristic, half and half, 512
#: samples: 0.003-0.008) to within the references' own noise (FLIP 0.006-0.015), at 0.35-0.47 of
#: its CPU time per frame; filtered importance sampling, with the
#: solid-angle mip chain, is unbiased only for lobes wider than the map's features (+20 % energy
#: on e = (300, 3000) near the studio map's lights at 128 samples) and keeps the footprint of its
#: sample (bias 0) when chosen.
DEFAULT_ENV_SAMPLES = 256
DEFAULT_IBL_SAMPLING = "mis"
DEFAULT_LOD_BIAS = 0.0
SHADINGS = ("pixel", "gouraud")


@dataclass(frozen=True)
class RenderSettings:
    """What to render, beyond the scene and the camera.

    width, height : output size in pixels.
    technique : "mdf" (spec), "normal-map" (paper's naive baseline) or "none" (no scratches).
    deformation : None, or a mode overriding every extension material's ``deformation``.
    samples : environment samples per shading point (under "mis": 3/4 of the lobe, 1/4 of the map).
    supersample : render at k× the size and box-filter down (anti-aliasing), 1 = off.
    use_environment : light with the environment (the renderer's or the scene's) if there is one.
    env_rotation : radians about +Y, None = the environment's own.
    env_intensity : radiance scale, None = the environment's own.
    background : show the environment behind the geometry (alpha stays 0 there).
    conformance_sampling : read every texture bilinearly from its base level, whatever its sampler's
        filters say (no mipmaps, no NEAREST): the texture sampling of spec §6.5, which the CPU
        reference renderer uses; ``burnish conform run`` turns it on.
    ibl_sampling : "filtered" (lobe importance sampling, lookups from the mip level of each
        sample's footprint), "unfiltered" (the same from level 0) or "mis" (lobe and map importance
        sampling, 3/4 : 1/4 of the samples, power heuristic, level-0 lookups).
    lod_bias : mip levels added to the filtered lookups' footprint level.
    newton_steps : 0 = the normative smooth unwarp; N = N Newton steps of the exact inverse
        (non-normative comparison variant).
    energy_conserving : None = each material's own flag, or an override (comparison only).
    shading : "pixel" (the viewer) or "gouraud" (per-vertex lighting of the undeformed lobe by
        the punctual lights: the unit of cost of the paper's Fig. 11, not a conformant mode).
    scratch_filter : how a minified scratch map is filtered: "farfield" (the footprint's
        moments of Δ widen the lobe, spec §4.10), "mip" (Δ decoded from the mipmapped scratch
        texture) or "base" (Δ from the base level only, no mipmaps: aliasing at one sample per
        pixel); None (default) = "farfield", or "base" under ``conformance_sampling`` (spec §6.5:
        base level everywhere, what the stored references sample). An explicit "farfield" with
        ``conformance_sampling`` reads the scratch texture from its base level and the far
        field's own moment textures through their mip chains (cases that judge the far field).
    farfield_taps : the far field's N × N moment lookups per footprint (spec eq. (F10)); None
        (default) = 2 where the environment lights the frame, 1 under punctual lights alone
        (programs.default_farfield_taps: the lookups' share of the frame differs by that much).
    """

    width: int = 512
    height: int = 512
    technique: str = "mdf"
    deformation: str | None = None
    samples: int = DEFAULT_ENV_SAMPLES
    supersample: int = 1
    use_environment: bool = True
    env_rotation: float | None = None
    env_intensity: float | None = None
    background: bool = True
    conformance_sampling: bool = False
    ibl_sampling: str = DEFAULT_IBL_SAMPLING
    lod_bias: float = DEFAULT_LOD_BIAS
    newton_steps: int = 0
    energy_conserving: bool | None = None
    shading: str = "pixel"
    scratch_filter: str | None = None
    farfield_taps: int | None = None

    def __post_init__(self):
        if self.technique not in TECHNIQUES:
            raise ValueError(f"technique {self.technique!r} is not one of {TECHNIQUES}")
        if self.width < 1 or self.height < 1:
            raise ValueError(f"size must be positive, got {self.width}x{self.height}")
        if not 1 <= self.supersample <= MAX_SUPERSAMPLE:
            raise ValueError(f"supersample must be 1…{MAX_SUPERSAMPLE}, got {self.supersample}")
        if self.samples < 1:
            raise ValueError(f"samples must be ≥ 1, got {self.samples}")
        if self.shading not in SHADINGS:
            raise ValueError(f"shading {self.shading!r} is not one of {SHADINGS}")
        if self.scratch_filter is not None and self.scratch_filter not in SCRATCH_FILTERS:
            raise ValueError(f"scratch_filter {self.scratch_filter!r} is not one of {SCRATCH_FILTERS} (or None)")
        if self.farfield_taps is not None and not (isinstance(self.farfield_taps, int)
                                                   and 1 <= self.farfield_taps <= MAX_FARFIELD_TAPS):
            raise ValueError(f"farfield_taps must be an integer 1…{MAX_FARFIELD_TAPS} or None, "
                             f"got {self.farfield_taps!r}")

    @property
    def effective_scratch_filter(self) -> str:
        """scratch_filter with None resolved: "base" under conformance_sampling, else "farfield"."""
        if self.scratch_filter is not None:
            return self.scratch_filter
        return "base" if self.conformance_sampling else "farfield"


_HEADLESS = None


def headless_context():
    """A standalone EGL OpenGL 4.1+ context, created once per process (no display needed)."""
    global _HEADLESS
    if _HEADLESS is None:
        import moderngl

        from burnish.errors import UsageError

        try:
            _HEADLESS = moderngl.create_context(standalone=True, backend="egl", require=410)
        except Exception as error:  # noqa: BLE001 - any driver failure becomes one clear line
            raise UsageError(f"cannot create an OpenGL 4.1 context through EGL ({error}); install Mesa "
                             "(Debian: libegl1 libegl-mesa0 libgl1-mesa-dri)") from error
    return _HEADLESS


@dataclass
class _GpuPrimitive:
    vbo: object
    ibo: object
    vaos: dict = field(default_factory=dict)   # program id → VertexArray


# --- the renderer -------------------------------------------------------------------------------

def _set(program, name: str, value) -> None:
    """Set a uniform if the program has it (the compiler drops what a variant does not use)."""
    if name in program:
        uniform = program[name]
        if isinstance(value, (bytes, bytearray)):
            uniform.write(value)
        else:
            uniform.value = value


def release_framebuffer(ctx, framebuffer, attachments: bool = True) -> None:
    """Release a framebuffer (and its attachments) safely.

    moderngl rebinds the last framebuffer it bound whenever it creates a new one; if that one
    was released, the rebind is GL_INVALID_OPERATION. So bind the default framebuffer (the
    window's, or name 0 of a standalone context) first.
    """
    default = ctx.screen if ctx.screen is not None else ctx.detect_framebuffer(0)
    default.use()
    if attachments:
        for attachment in framebuffer.color_attachments:
            attachment.release()
        if framebuffer.depth_attachment is not None:
            framebuffer.depth_attachment.release()
    framebuffer.release()


class Renderer:
    """Draws one scene; GPU resources are created on first use and kept until :meth:`release`.

    Parameters
    ----------
    ctx : moderngl.Context (EGL standalone, or a window's)
    scene : burnish.scene.model.Scene
    environment : an Environment overriding ``scene.environment`` (None keeps the scene's).
    programs : a ProgramCache to share between renderers (one is made if omitted).
    """

    def __init__(self, ctx, scene: Scene, environment: Environment | None = None,
                 programs: ProgramCache | None = None):
        self.ctx = ctx
        self.scene = scene
        self.programs = programs if programs is not None else ProgramCache(ctx)
        self.warnings: list[str] = []
        self._primitives: dict[int, _GpuPrimitive] = {}
        self._textures: dict[tuple[int, bool], object] = {}
        self._samplers: dict[tuple, object] = {}
        self._fbo = None
        self._fbo_size = None
        self._env_source = environment if environment is not None else scene.environment
        self._env: GpuEnvironment | None = None
        self._background_vao = None
        self._conformance_sampling = False   # set by draw() from its RenderSettings
        self._scratch_filter = "farfield"     # likewise
        self._moments: dict[tuple[int, float], tuple[object, object]] = {}
        if len(scene.lights) > MAX_LIGHTS:
            self.warnings.append(f"{len(scene.lights)} lights: only the first {MAX_LIGHTS} are drawn")
        for material in scene.materials:
            if material.alpha_mode == "BLEND":
                self.warnings.append(f"material {material.name!r}: alphaMode BLEND is drawn as OPAQUE")

    # resources

    @property
    def environment(self) -> Environment | None:
        return self._env_source

    def set_environment(self, environment: Environment | None) -> None:
        if self._env is not None:
            self._env.release()
            self._env = None
        self._env_source = environment

    def _gpu_environment(self) -> GpuEnvironment | None:
        if self._env_source is None:
            return None
        if self._env is None:
            self._env = GpuEnvironment.upload(self.ctx, self._env_source)
        return self._env

    def _gpu_primitive(self, primitive: Primitive) -> _GpuPrimitive:
        gpu = self._primitives.get(id(primitive))
        if gpu is None:
            data, indices = vertex_data(primitive)
            gpu = _GpuPrimitive(self.ctx.buffer(data.tobytes()), self.ctx.buffer(indices.tobytes()))
            self._primitives[id(primitive)] = gpu
        return gpu

    def _vao(self, primitive: Primitive, program) -> object:
        gpu = self._gpu_primitive(primitive)
        vao = gpu.vaos.get(program.glo)
        if vao is None:
            vao = self.ctx.vertex_array(program, [(gpu.vbo, VERTEX_FORMAT, *VERTEX_ATTRIBUTES)],
                                        gpu.ibo, index_element_size=4, skip_errors=True)
            gpu.vaos[program.glo] = vao
        return vao

    def _texture(self, ref: TextureRef, srgb: bool):
        key = (id(ref.texture), srgb)
        texture = self._textures.get(key)
        if texture is not None:
            return texture
        image = np.ascontiguousarray(ref.texture.image)
        if image.ndim == 2:
            image = image[..., None]
        h, w, c = image.shape
        data, dtype = texture_payload(image, ref.texture.bits, srgb)
        texture = self.ctx.texture((w, h), c, data, dtype=dtype)
        if c == 1:
            texture.swizzle = "RRR1"
        elif c == 2:
            texture.swizzle = "RRRG"
        texture.build_mipmaps()
        self._textures[key] = texture
        return texture

    def _sampler(self, ref: TextureRef, texture, base_level: bool = False, trilinear: bool = False):
        t = ref.texture
        min_filter = t.min_filter if t.min_filter is not None else GL_LINEAR_MIPMAP_LINEAR
        mag_filter = t.mag_filter if t.mag_filter is not None else GL_LINEAR
        if self._conformance_sampling or base_level:   # spec §6.5: bilinear, base level only
            min_filter = mag_filter = GL_LINEAR
        if trilinear:   # the far field's moment textures: always their footprint's level
            min_filter, mag_filter = GL_LINEAR_MIPMAP_LINEAR, GL_LINEAR
        key = (t.wrap_s, t.wrap_t, min_filter, mag_filter)
        sampler = self._samplers.get(key)
        if sampler is None:
            # MIRRORED_REPEAT clamps here and is folded in the shader (textures.glsl sampleSlot).
            sampler = self.ctx.sampler(repeat_x=t.wrap_s == REPEAT,
                                       repeat_y=t.wrap_t == REPEAT,
                                       filter=(min_filter, mag_filter))
            self._samplers[key] = sampler
        return sampler

    def _bind_texture(self, program, name: str, ref: TextureRef, srgb: bool, unit: int,
                      base_level: bool = False) -> None:
        texture = self._texture(ref, srgb)
        texture.use(location=unit)
        self._sampler(ref, texture, base_level).use(location=unit)
        _set(program, name, unit)
        mirror = name[:-len("Texture")] + "Mirror" if name.endswith("Texture") else name[:-len("texture")] + "mirror"
        _set(program, mirror, mirror_axes(ref))

    # uniforms

    def _bind_material(self, program, material: Material) -> None:
        _set(program, "u_Material_baseColorFactor", tuple(float(x) for x in material.base_color))
        _set(program, "u_Material_metallicFactor", float(material.metallic))
        _set(program, "u_Material_roughnessFactor", float(material.roughness))
        _set(program, "u_Material_emissiveFactor", tuple(float(x) for x in material.emissive))
        _set(program, "u_Material_alphaCutoff", float(material.alpha_cutoff))
        unit = ENVIRONMENT_UNIT + 1
        slots = (("baseColor", material.base_color_texture, True),
                 ("metallicRoughness", material.metallic_roughness_texture, False),
                 ("normal", material.normal_texture, False),
                 ("occlusion", material.occlusion_texture, False),
                 ("emissive", material.emissive_texture, True))
        for slot, ref, srgb in slots:
            if ref is None or f"u_Material_{slot}Texture" not in program:
                continue
            self._bind_texture(program, f"u_Material_{slot}Texture", ref, srgb, unit)
            unit += 1
            _set(program, f"u_Material_{slot}UVTransform", uv_transform(ref))
            _set(program, f"u_Material_{slot}TexCoord", int(ref.texcoord))
        if material.normal_texture is not None:
            _set(program, "u_Material_normalScale", float(material.normal_texture.scale))
        if material.occlusion_texture is not None:
            _set(program, "u_Material_occlusionStrength", float(material.occlusion_texture.scale))
        ext = material.scratched
        if ext is not None:
            _set(program, "u_ScratchedAniso_exponents", tuple(float(x) for x in ext.exponents))
            _set(program, "u_ScratchedAniso_wardRoughness", tuple(float(x) for x in ext.ward_roughness))
            _set(program, "u_ScratchedAniso_rotation", float(ext.rotation))
            ref = ext.scratch
            if ref is not None and "u_ScratchedAniso_scratchMomentsA" in program:
                unit = self._bind_moments(program, ref, unit)   # the far field reads these as well
            if ref is not None and "u_ScratchedAniso_scratchTexture" in program:
                self._bind_texture(program, "u_ScratchedAniso_scratchTexture", ref, False, unit,
                                   base_level=self._scratch_filter == "base")
                unit += 1
            if ref is not None:
                transform = ref.transform
                r = 0.0 if transform is None else float(transform.rotation)
                signs = (1.0, 1.0) if transform is None else tuple(
                    -1.0 if s < 0.0 else 1.0 for s in transform.scale)
                _set(program, "u_ScratchedAniso_scratchUVTransform", uv_transform(ref))
                _set(program, "u_ScratchedAniso_scratchTexCoord", int(ref.texcoord))
                _set(program, "u_ScratchedAniso_scratchScale", float(ref.scale))
                _set(program, "u_ScratchedAniso_scratchRotation", (float(np.cos(r)), float(np.sin(r))))
                _set(program, "u_ScratchedAniso_scratchScaleSign", signs)
        aniso = material.anisotropy
        if aniso is not None:
            _set(program, "u_Anisotropy_strength", float(aniso.strength))
            _set(program, "u_Anisotropy_rotation", (float(np.cos(aniso.rotation)), float(np.sin(aniso.rotation))))
            if aniso.texture is not None and "u_Anisotropy_texture" in program:
                self._bind_texture(program, "u_Anisotropy_texture", aniso.texture, False, unit)
                unit += 1
                _set(program, "u_Anisotropy_UVTransform", uv_transform(aniso.texture))
                _set(program, "u_Anisotropy_texCoord", int(aniso.texture.texcoord))

    def _moment_textures(self, ref: TextureRef):
        """The far field's two textures of a scratch map and scale (scratch_moments.py)."""
        from .scratch_moments import scratch_moments

        key = (id(ref.texture), float(ref.scale))
        textures = self._moments.get(key)
        if textures is None:
            t = ref.texture
            first, second = scratch_moments(t.image, t.bits, float(ref.scale), t.wrap_s == REPEAT, t.wrap_t == REPEAT)
            h, w = first.shape[:2]
            textures = tuple(self.ctx.texture((w, h), m.shape[-1], m.tobytes(), dtype="f4") for m in (first, second))
            for texture in textures:
                texture.build_mipmaps()   # a box filter: moments average linearly
            self._moments[key] = textures
        return textures

    def _bind_moments(self, program, ref: TextureRef, unit: int) -> int:
        """Bind the moment textures from ``unit`` on (trilinear, the scratch map's wraps); next free unit."""
        for name, texture in zip(("u_ScratchedAniso_scratchMomentsA", "u_ScratchedAniso_scratchMomentsB"),
                                 self._moment_textures(ref)):
            texture.use(location=unit)
            self._sampler(ref, texture, trilinear=True).use(location=unit)
            _set(program, name, unit)
            unit += 1
        image = ref.texture.image
        _set(program, "u_ScratchedAniso_scratchSize", (float(image.shape[1]), float(image.shape[0])))
        _set(program, "u_ScratchedAniso_scratchMirror", mirror_axes(ref))
        return unit

    def _bind_lights(self, program, lights: list[Light]) -> None:
        if "u_Light_count" not in program:
            return
        for name, value in light_uniforms(lights).items():
            if name not in program:
                continue
            if name == "u_Light_count":
                program[name].value = value
            else:
                program[name].write(value[:max(program[name].array_length, 1)].tobytes())

    # drawing

    def _framebuffer(self, width: int, height: int):
        if self._fbo_size != (width, height):
            if self._fbo is not None:
                self._framebuffer_release()
            color = self.ctx.texture((width, height), 4, dtype="f4")
            color.filter = (GL_NEAREST, GL_NEAREST)
            depth = self.ctx.depth_renderbuffer((width, height))
            self._fbo = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
            self._fbo_size = (width, height)
        return self._fbo

    def shading_options(self, settings: RenderSettings) -> ShadingOptions:
        use_ibl = settings.use_environment and self._env_source is not None
        return ShadingOptions(settings.technique, settings.deformation, use_ibl, bool(self.scene.lights),
                              ibl_sampling=settings.ibl_sampling, newton_steps=settings.newton_steps,
                              energy_conserving=settings.energy_conserving,
                              scratch_filter=settings.effective_scratch_filter,
                              farfield_taps=settings.farfield_taps if settings.farfield_taps is not None
                              else default_farfield_taps(use_ibl))

    def draw(self, view: View, settings: RenderSettings, framebuffer=None, size=None) -> None:
        """Draw into ``framebuffer`` (default: the renderer's own at the supersampled size)."""
        import moderngl

        ctx = self.ctx
        k = settings.supersample
        if framebuffer is None:
            size = (settings.width * k, settings.height * k)
            framebuffer = self._framebuffer(*size)
        framebuffer.use()
        ctx.viewport = (0, 0, *size)
        ctx.disable(moderngl.BLEND)
        ctx.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        options = self.shading_options(settings)
        self._conformance_sampling = settings.conformance_sampling
        self._scratch_filter = settings.effective_scratch_filter
        env = self._gpu_environment() if options.use_ibl else None
        rotation = settings.env_rotation if settings.env_rotation is not None else (
            self._env_source.rotation if self._env_source is not None else 0.0)
        intensity = settings.env_intensity if settings.env_intensity is not None else (
            self._env_source.intensity if self._env_source is not None else 1.0)

        if env is not None and settings.background:
            program = self.programs.get("background.vert", "background.frag", ())
            env.bind(program, ENVIRONMENT_UNIT, rotation, intensity)
            _set(program, "u_Camera_inverseViewProjection", mat4_bytes(np.linalg.inv(view.view_projection)))
            if self._background_vao is None:
                self._background_vao = ctx.vertex_array(program, [])
            ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            self._background_vao.render(moderngl.TRIANGLES, vertices=3)

        ctx.enable(moderngl.DEPTH_TEST)
        try:
            view_projection = mat4_bytes(view.view_projection)
            eye = tuple(float(x) for x in view.eye)
            for instance in self.scene.instances:
                material = self.scene.material_of(instance.primitive)
                if settings.shading == "gouraud":
                    program = self.programs.get("gouraud.vert", "gouraud.frag", gouraud_defines(material, options))
                else:
                    program = self.programs.get("surface.vert", "surface.frag", material_defines(material, options))
                _set(program, "u_Camera_viewProjection", view_projection)
                _set(program, "u_Camera_eye", eye)
                world = np.asarray(instance.world, dtype=np.float64)
                det = float(np.linalg.det(world[:3, :3]))
                _set(program, "u_Model_matrix", mat4_bytes(world))
                normal_matrix = np.linalg.inv(world[:3, :3]).T if det != 0.0 else np.eye(3)
                _set(program, "u_Model_normalMatrix", mat4_bytes(normal_matrix))
                _set(program, "u_Model_handedness", -1.0 if det < 0.0 else 1.0)
                self._bind_material(program, material)
                self._bind_lights(program, self.scene.lights)
                if env is not None and options.use_ibl:
                    env.bind(program, ENVIRONMENT_UNIT, rotation, intensity)
                    _set(program, "u_Environment_sampleCount", int(settings.samples))
                    _set(program, "u_Environment_lodBias", float(settings.lod_bias))
                ctx.front_face = "cw" if det < 0.0 else "ccw"
                if material.double_sided:
                    ctx.disable(moderngl.CULL_FACE)
                else:
                    ctx.enable(moderngl.CULL_FACE)
                    ctx.cull_face = "back"
                self._vao(instance.primitive, program).render(moderngl.TRIANGLES)
        finally:
            # Leave the context as found, also when a program fails to build: a sampler object left
            # bound overrides the parameters of any texture bound to its unit later (test_gl_state.py).
            ctx.clear_samplers()
            ctx.front_face = "ccw"
            ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)

    def read(self, settings: RenderSettings) -> np.ndarray:
        """The last :meth:`draw` into the own framebuffer, as (H, W, 4) float32, row 0 at the top,
        box-filtered by the supersampling factor."""
        k = settings.supersample
        w, h = settings.width * k, settings.height * k
        raw = self._framebuffer(w, h).read(components=4, dtype="f4")
        image = np.frombuffer(raw, dtype=np.float32).reshape(h, w, 4)[::-1]
        if k > 1:
            image = image.reshape(settings.height, k, settings.width, k, 4).mean(axis=(1, 3), dtype=np.float64)
        return np.ascontiguousarray(image, dtype=np.float32)

    def render(self, view: View, settings: RenderSettings) -> np.ndarray:
        """Draw and read back: (H, W, 4) float32 linear radiance + coverage."""
        self.draw(view, settings)
        return self.read(settings)

    @property
    def color_texture(self):
        """The RGBA32F texture of the own framebuffer (for a window's display pass)."""
        return None if self._fbo is None else self._fbo.color_attachments[0]

    def release(self) -> None:
        for gpu in self._primitives.values():
            for vao in gpu.vaos.values():
                vao.release()
            gpu.vbo.release()
            gpu.ibo.release()
        self._primitives.clear()
        for texture in self._textures.values():
            texture.release()
        self._textures.clear()
        for textures in self._moments.values():
            for texture in textures:
                texture.release()
        self._moments.clear()
        for sampler in self._samplers.values():
            sampler.release()
        self._samplers.clear()
        if self._env is not None:
            self._env.release()
            self._env = None
        if self._fbo is not None:
            self._framebuffer_release()

    def _framebuffer_release(self) -> None:
        release_framebuffer(self.ctx, self._fbo)
        self._fbo, self._fbo_size = None, None
