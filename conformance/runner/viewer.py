"""Rendering a case with the GL reference viewer (the candidate of ``burnish conform run``).

The viewer renders with ``conformance_sampling`` (spec §6.5: bilinear base level, no mipmaps)
and supersamples with the case's N × N pattern: its supersampled pixel centres are the
reference's stratum centres, so both renderers evaluate the same sub-pixel points.
"""

from __future__ import annotations

#: Environment samples per shading point when a case does not say. Every environment case says
#: 256, the viewer's default (burnish.viewer.renderer.DEFAULT_ENV_SAMPLES, multiple importance
#: sampling of lobe and map).
DEFAULT_SAMPLES = 256


#: Environment cases the unmodified viewer fails under the budget (case id → interior fail share
#: measured; budget limit 0.5 %). Empty: the viewer at its default (multiple importance sampling of
#: lobe and map) passes all 25 at 256 samples (interior fail shares 0-0.18 %, fig15-close-up-cam1-studio
#: the highest; at 512, the cases' count until then, 0-0.08 %). History: with filtered importance sampling it failed
#: 14 (issue 14); with MIS 512 six remained, all under the 19-stop studio map, where the stored
#: references had 128 samples per pixel and rarely found the lamp through a sharp lobe's tail
#: (heavy-tailed noise their variance estimate did not see: the reference was 0.4-0.55 of a
#: 1024-sample render at the failing pixels). Those seven studio references were re-rendered at
#: 1024 samples per pixel (issue 13, where the C++ renderer showed the same gap) and the viewer
#: passes them (fail shares 0.000-0.073 %). The route test (conformance/tests/test_conform_route.py)
#: fails on any environment case the viewer fails that is not listed here, and on a listed case
#: that passes, so the list cannot go stale.
VIEWER_ENVIRONMENT_BIAS: dict[str, float] = {}

#: Texture filtering of :func:`render_case`: the contract's (§6.5), or trilinear mipmapping as a
#: normal engine does it (to measure what the contract's rule is worth; it fails cases).
TEXTURE_FILTERINGS = ("bilinear-base-level", "trilinear")
GL_LINEAR, GL_LINEAR_MIPMAP_LINEAR = 0x2601, 0x2703


def render_case(case, programs=None, scene_hook=None, technique=None, texture_filtering="bilinear-base-level",
                samples=None):
    """(H, W, 3) float32 linear radiance of ``case`` drawn by the viewer.

    programs : a ProgramCache to use (mutants pass one built on a modified shader folder)
    scene_hook : called with the loaded scene before drawing (mutants that corrupt the scene)
    technique : overrides the case's technique (mutants: naive normal mapping)
    texture_filtering : one of :data:`TEXTURE_FILTERINGS`
    samples : environment samples per shading point in place of the case's ``viewer.samples``
        (quick looks, the diagnosis; the verdict is meant for the case's own count)
    """
    from burnish.viewer.camera import choose_view
    from burnish.viewer.renderer import Renderer, RenderSettings, headless_context

    if texture_filtering not in TEXTURE_FILTERINGS:
        raise ValueError(f"texture_filtering {texture_filtering!r} is not one of {TEXTURE_FILTERINGS}")
    scene = case.scene()
    trilinear = texture_filtering == "trilinear"
    if trilinear:   # every texture's sampler asks for trilinear mipmapping (the viewer builds mipmaps)
        for texture in _textures(scene):
            texture.min_filter, texture.mag_filter = GL_LINEAR_MIPMAP_LINEAR, GL_LINEAR
    if scene_hook is not None:
        scene_hook(scene)
    width, height = case.size
    view = choose_view(scene, width / height, case.data["camera"])
    settings = RenderSettings(width, height, technique=technique or case.data["technique"],
                              samples=samples or case.data.get("viewer", {}).get("samples", DEFAULT_SAMPLES),
                              supersample=case.data["supersample"],
                              # at a distance (spec §6.7) the viewer filters the minified scratch map its own way
                              conformance_sampling=not trilinear and not case.at_distance,
                              use_environment=scene.environment is not None)
    ctx = headless_context()
    renderer = Renderer(ctx, scene, programs=programs)
    try:
        image = renderer.render(view, settings)
    finally:
        renderer.release()
    return image[..., :3].copy()


def _textures(scene):
    """Every distinct Texture the scene's materials read."""
    seen = {}
    for material in scene.materials:
        refs = [material.base_color_texture, material.metallic_roughness_texture, material.normal_texture,
                material.occlusion_texture, material.emissive_texture]
        if material.scratched is not None:
            refs.append(material.scratched.scratch)
        if material.anisotropy is not None:
            refs.append(material.anisotropy.texture)
        for ref in refs:
            if ref is not None:
                seen[id(ref.texture)] = ref.texture
    return list(seen.values())
