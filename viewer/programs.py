"""Shader variants: the define list of a (material, options) pair, #include resolution, and the
program cache.

A program carries only what its material uses (STYLE.md): :func:`material_defines` is the one
function that turns a scene-model material and the render options into defines of the fixed
families ``MATERIAL_*`` (an extension is on), ``DISTRIBUTION_*``, ``DEFORMATION_*``,
``TECHNIQUE_*``, ``HAS_*_MAP`` (a texture is present) and ``USE_*`` (a renderer feature); its
sorted tuple keys :class:`ProgramCache`. No feature is switched by a runtime uniform.

:func:`build_source` resolves ``#include "file.glsl"`` (each file once) and evaluates the
conditional directives in Python, so the source handed to the driver is exactly the code the
variant compiles: a material without the extension contains no deformation code, a distribution
only its own D (tests inspect this text). Only ``defined(NAME)`` expressions combined with
``!``, ``&&``, ``||`` and parentheses are accepted in ``#if``/``#elif``; anything else is an
error, so the Python evaluation can never disagree with the GLSL preprocessor.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from burnish.scene.model import Material

from .gpu_data import GL_LINEAR, GL_LINEAR_MIPMAP_LINEAR
from .scratch_moments import MOMENT_MAX_SIZE

SHADER_DIR = Path(__file__).resolve().parent / "shaders"


def patched_shader_copy(folder, patches, who: str) -> Path:
    """Copy the viewer's shaders into ``folder``/shaders and apply ``patches`` there, each
    (file name, old text, new text) replacing text found exactly once (a planted bug, a bench's
    ablation). ``who`` names the caller in the error raised when a patch no longer matches."""
    import shutil

    target = Path(folder) / "shaders"
    shutil.copytree(SHADER_DIR, target)
    for name, old, new in patches:
        path = target / name
        text = path.read_text()
        if text.count(old) != 1:
            raise RuntimeError(f"{who}: {name} contains {old!r} {text.count(old)} times, not once; "
                               "update it to the current shader")
        path.write_text(text.replace(old, new))
    return target

#: GLSL 4.10 core: the newest version macOS offers; llvmpipe and every desktop driver accept it.
#: (bitfieldReverse, used by the Hammersley set, needs 4.00.)
GLSL_VERSION = "#version 410 core"

TECHNIQUES = ("mdf", "normal-map", "none")
DEFORMATIONS = ("none", "linear", "smooth")
#: Most Newton steps of the exact smooth inverse: 12 reach float64 rounding everywhere (DESIGN §4).
MAX_NEWTON_STEPS = 16
IBL_SAMPLINGS = ("filtered", "unfiltered", "mis")
#: How the scratch map is filtered at minification: "farfield" (the footprint's moments of Δ widen
#: the lobe, spec §4.10: USE_SCRATCH_FARFIELD), "mip" (Δ from the mipmapped scratch texture, the
#: asset's sampler) or "base" (Δ from the base level only: aliasing at one sample per pixel).
SCRATCH_FILTERS = ("farfield", "mip", "base")
#: Far-field moment lookups per footprint side (spec eq. (F10)): N × N trilinear taps over the
#: footprint. 1 gives the moments the pixel box's variance; 2 also its shape. The default depends
#: on what lights the frame (default_farfield_taps), because the lookups' share of the frame does:
#: under punctual lights alone one lookup meets the far field's accuracy bars on the minification
#: ladder (FLIP share of mipmapped Δ's 0.327, 0.286, 0.312 at 8, 16, 32 : 1) and 2 × 2 costs +63 %
#: of its frame (llvmpipe, ladder 8 : 1 at 512²: 37.1 → 60.4 ms); under an environment one lookup
#: misses the relative-L1 bar at 8 : 1 (0.365 against ⅓, 2 × 2: 0.327) and 2 × 2 costs +6.5 % of
#: the frame at 16 samples, +1 % at 64, +1.5 % at 256 (256²: 111 → 118, 391 → 394, 1401 → 1422 ms).
DEFAULT_FARFIELD_TAPS = 1
ENVIRONMENT_FARFIELD_TAPS = 2
MAX_FARFIELD_TAPS = 4
DISTRIBUTION_DEFINES = {"ashikhmin-shirley": "DISTRIBUTION_ASHIKHMIN_SHIRLEY",
                        "ward": "DISTRIBUTION_WARD", "ggx": "DISTRIBUTION_GGX"}


class ShaderError(RuntimeError):
    """A shader source that cannot be assembled or compiled (a bug in the viewer, not the asset)."""


@dataclass(frozen=True)
class ShadingOptions:
    """Renderer-wide choices that select shader variants.

    technique : "mdf" (the spec), "normal-map" (the paper's naive baseline, spec eq. (42)) or
        "none" (ignore the scratch map).
    deformation : None (each material's own mode) or a mode that overrides it.
    use_ibl, use_punctual : environment light and KHR_lights_punctual lights present.
    ibl_sampling : "filtered" (importance sampling of the lobe with filtered lookups from the mip
        chain), "unfiltered" (the same with level-0 lookups: USE_IBL_UNFILTERED) or "mis" (lobe and
        map importance sampling combined by the power heuristic, level-0 lookups: USE_IBL_MIS).
    newton_steps : 0 (the normative smooth unwarp, spec eq. (28)) or N > 0 steps of the exact
        inverse (non-normative, spec eq. (33)): UNWARP_SMOOTH_NEWTON_STEPS=N.
    energy_conserving : None (each material's own flag) or an override.
    scratch_filter : one of SCRATCH_FILTERS; "farfield" compiles USE_SCRATCH_FARFIELD into
        programs with a scratch map of at most MOMENT_MAX_SIZE texels a side and the default
        trilinear sampler, under the ``mdf`` technique with a linear or smooth deformation (other
        maps: "mip").
    farfield_taps : N, the far field's N × N moment lookups per footprint (spec eq. (F10)),
        1…MAX_FARFIELD_TAPS (see :func:`default_farfield_taps`); N > 1 compiles FARFIELD_TAPS=N
        into far-field programs.
    """

    technique: str = "mdf"
    deformation: str | None = None
    use_ibl: bool = False
    use_punctual: bool = True
    ibl_sampling: str = "filtered"
    newton_steps: int = 0
    energy_conserving: bool | None = None
    scratch_filter: str = "farfield"
    farfield_taps: int = DEFAULT_FARFIELD_TAPS

    def __post_init__(self):
        if self.technique not in TECHNIQUES:
            raise ValueError(f"technique {self.technique!r} is not one of {TECHNIQUES}")
        if self.deformation is not None and self.deformation not in DEFORMATIONS:
            raise ValueError(f"deformation {self.deformation!r} is not one of {DEFORMATIONS}")
        if self.ibl_sampling not in IBL_SAMPLINGS:
            raise ValueError(f"ibl_sampling {self.ibl_sampling!r} is not one of {IBL_SAMPLINGS}")
        if not 0 <= self.newton_steps <= MAX_NEWTON_STEPS:
            raise ValueError(f"newton_steps must be 0…{MAX_NEWTON_STEPS}, got {self.newton_steps}")
        if self.scratch_filter not in SCRATCH_FILTERS:
            raise ValueError(f"scratch_filter {self.scratch_filter!r} is not one of {SCRATCH_FILTERS}")
        if not (isinstance(self.farfield_taps, int) and 1 <= self.farfield_taps <= MAX_FARFIELD_TAPS):
            raise ValueError(f"farfield_taps must be an integer 1…{MAX_FARFIELD_TAPS}, got {self.farfield_taps!r}")


def default_farfield_taps(use_ibl: bool) -> int:
    """The far field's lookups per footprint side when none is asked for: ENVIRONMENT_FARFIELD_TAPS
    (2 × 2) where an environment lights the frame, DEFAULT_FARFIELD_TAPS (1) under punctual lights
    alone: the cheapest setting that meets the far field's accuracy bars in each (measured above)."""
    return ENVIRONMENT_FARFIELD_TAPS if use_ibl else DEFAULT_FARFIELD_TAPS


#: The scratch sampler filters under which the far field replaces the scratch texture: its
#: textures are read trilinearly, which is the per-texel lookup only for these (GL enums).
_TRILINEAR_MIN, _LINEAR_MAG = (None, GL_LINEAR_MIPMAP_LINEAR), (None, GL_LINEAR)


def _far_field_applies(texture) -> bool:
    """The far field needs a map within MOMENT_MAX_SIZE (memory bound) and the default trilinear
    sampler (an asset that asks for NEAREST or no mipmaps gets exactly what it asked for: "mip")."""
    return (max(texture.image.shape[:2]) <= MOMENT_MAX_SIZE and texture.min_filter in _TRILINEAR_MIN
            and texture.mag_filter in _LINEAR_MAG)


def _has_diffuse(material: Material) -> bool:
    """Whether f_d (spec eq. (16)) can be nonzero somewhere on the material: metallic below 1 (its
    factor, or a metallic-roughness texture that scales it) and a base colour factor that is not
    black. Environment light integrates f_d by its own samples (ibl.glsl), which metals skip."""
    metallic_below_one = material.metallic < 1.0 or material.metallic_roughness_texture is not None
    return metallic_below_one and any(c > 0.0 for c in material.base_color[:3])


def material_defines(material: Material, options: ShadingOptions) -> tuple[str, ...]:
    """The sorted define tuple of the surface program for ``material`` under ``options``.

    - Without EXT_materials_scratched_anisotropy: core glTF, DISTRIBUTION_GGX (isotropic, or
      MATERIAL_ANISOTROPY with KHR_materials_anisotropy); no technique or deformation defines,
      so the three techniques share one program.
    - With it: MATERIAL_SCRATCHED_ANISOTROPY and the material's DISTRIBUTION_*; then per technique
      ``mdf``: DEFORMATION_<mode> (``none`` when there is no scratch texture, since Δ = 0 makes
      every mode the identity), HAS_SCRATCH_MAP, ENERGY_CONSERVING and USE_SCRATCH_FARFIELD
      (scratch_filter "farfield", with FARFIELD_TAPS=N for N > 1 taps) where they matter;
      ``normal-map``: TECHNIQUE_NORMAL_MAP (+ HAS_SCRATCH_MAP), no deformation code;
      ``none``: TECHNIQUE_NONE, DEFORMATION_NONE, no scratch texture.
    - Under environment light, MATERIAL_DIFFUSE where f_d can be nonzero (_has_diffuse): the
      diffuse term's own samples; a metal (metallic 1, no metallic texture) does without them.
    """
    defines: set[str] = set()
    ext = material.scratched
    distribution = ext.distribution if ext is not None else "ggx"
    if distribution not in DISTRIBUTION_DEFINES:
        raise ValueError(f"distribution {distribution!r} is not one of {tuple(DISTRIBUTION_DEFINES)}")
    defines.add(DISTRIBUTION_DEFINES[distribution])
    if distribution == "ggx" and material.anisotropy is not None:
        defines.add("MATERIAL_ANISOTROPY")
        if material.anisotropy.texture is not None:
            defines.add("HAS_ANISOTROPY_MAP")
    if ext is not None:
        defines.add("MATERIAL_SCRATCHED_ANISOTROPY")
        has_scratch = ext.scratch is not None
        if options.technique == "mdf":
            mode = options.deformation or ext.deformation
            if mode not in DEFORMATIONS:
                raise ValueError(f"deformation {mode!r} is not one of {DEFORMATIONS}")
            if not has_scratch:
                mode = "none"
            defines.add(f"DEFORMATION_{mode.upper()}")
            if mode != "none":
                defines.add("HAS_SCRATCH_MAP")
                energy = ext.energy_conserving if options.energy_conserving is None else options.energy_conserving
                if energy:
                    defines.add("ENERGY_CONSERVING")
                if options.scratch_filter == "farfield" and _far_field_applies(ext.scratch.texture):
                    defines.add("USE_SCRATCH_FARFIELD")
                    if options.farfield_taps > 1:
                        defines.add(f"FARFIELD_TAPS={options.farfield_taps}")
            if mode == "smooth" and options.newton_steps > 0:
                defines.add(f"UNWARP_SMOOTH_NEWTON_STEPS={options.newton_steps}")
        elif options.technique == "normal-map":
            defines.add("TECHNIQUE_NORMAL_MAP")
            if has_scratch:
                defines.add("HAS_SCRATCH_MAP")
        else:
            defines.update(("TECHNIQUE_NONE", "DEFORMATION_NONE"))
    for slot, define in (("base_color_texture", "HAS_BASE_COLOR_MAP"),
                         ("metallic_roughness_texture", "HAS_METALLIC_ROUGHNESS_MAP"),
                         ("normal_texture", "HAS_NORMAL_MAP"),
                         ("occlusion_texture", "HAS_OCCLUSION_MAP"),
                         ("emissive_texture", "HAS_EMISSIVE_MAP")):
        if getattr(material, slot) is not None:
            defines.add(define)
    if material.alpha_mode == "MASK":
        defines.add("ALPHA_MODE_MASK")
    if options.use_ibl:
        defines.add("USE_IBL")
        if _has_diffuse(material):
            defines.add("MATERIAL_DIFFUSE")
        if options.ibl_sampling == "unfiltered":
            defines.add("USE_IBL_UNFILTERED")
        elif options.ibl_sampling == "mis":
            defines.add("USE_IBL_MIS")
    if options.use_punctual:
        defines.add("USE_PUNCTUAL")
    return tuple(sorted(defines))


def gouraud_defines(material: Material, options: ShadingOptions) -> tuple[str, ...]:
    """The sorted define tuple of the Gouraud program (gouraud.vert) for ``material``.

    The material's distribution with the undeformed lobe (TECHNIQUE_NONE, DEFORMATION_NONE) and
    no texture: per-vertex lighting cannot read per-pixel maps. Punctual lights only.
    """
    undeformed = material_defines(material, ShadingOptions("none", use_ibl=False, use_punctual=options.use_punctual))
    return tuple(d for d in undeformed if not d.startswith("HAS_") and d != "ALPHA_MODE_MASK")


# --- #include and conditional directives --------------------------------------------------------

_DIRECTIVE = re.compile(r"^\s*#\s*(\w+)\s*(.*?)\s*$")
_INCLUDE = re.compile(r'^"([^"]+)"$')
_TOKEN = re.compile(r"\s*(defined|\(|\)|!|&&|\|\||[A-Za-z_]\w*|\d+)")


def _evaluate(expression: str, defined: set[str], where: str) -> bool:
    """Evaluate a ``#if`` expression made of defined(NAME), !, &&, ||, parentheses, 0 and 1."""
    tokens, pos = [], 0
    while pos < len(expression):
        match = _TOKEN.match(expression, pos)
        if not match:
            raise ShaderError(f"{where}: unsupported #if expression {expression!r}")
        tokens.append(match.group(1))
        pos = match.end()
        while pos < len(expression) and expression[pos].isspace():
            pos += 1
    index = 0

    def peek():
        return tokens[index] if index < len(tokens) else None

    def take(expected=None):
        nonlocal index
        token = peek()
        if token is None or (expected is not None and token != expected):
            raise ShaderError(f"{where}: malformed #if expression {expression!r}")
        index += 1
        return token

    def primary():
        token = take()
        if token == "!":
            return not primary()
        if token == "(":
            value = disjunction()
            take(")")
            return value
        if token == "defined":
            if peek() == "(":
                take("(")
                name = take()
                take(")")
            else:
                name = take()
            return name in defined
        if token in ("0", "1"):
            return token == "1"
        raise ShaderError(f"{where}: only defined(NAME) is allowed in #if, got {token!r}")

    def conjunction():
        value = primary()
        while peek() == "&&":
            take()
            value = primary() and value
        return value

    def disjunction():
        value = conjunction()
        while peek() == "||":
            take()
            value = conjunction() or value
        return value

    result = disjunction()
    if index != len(tokens):
        raise ShaderError(f"{where}: malformed #if expression {expression!r}")
    return result


@dataclass
class ShaderSource:
    """An assembled shader: the text for the driver and, per line, the file and line it came from."""

    text: str
    origin: list[tuple[str, int]]

    def describe_line(self, line: int) -> str:
        """'file.glsl:12' for a 1-based line of :attr:`text` (as in driver messages)."""
        if 1 <= line <= len(self.origin):
            name, number = self.origin[line - 1]
            return f"{name}:{number}"
        return f"line {line}"


def _search(name: str, search_dirs: tuple[Path, ...]) -> Path:
    for folder in search_dirs:
        candidate = folder / name
        if candidate.is_file():
            return candidate
    raise ShaderError(f"#include {name!r}: not found in {', '.join(str(d) for d in search_dirs)}")


def build_source(stage: str, defines: tuple[str, ...] | list[str],
                 search_dirs: tuple[Path, ...] = (SHADER_DIR,)) -> ShaderSource:
    """Assemble ``stage`` (a file in ``search_dirs``) for ``defines``.

    The result starts with the version line and one ``#define`` per define, then the active lines
    of the stage and its includes (each file once, in first-include order). A define written
    ``NAME=VALUE`` (a value define, e.g. ``UNWARP_SMOOTH_NEWTON_STEPS=3``) becomes
    ``#define NAME VALUE``; ``defined(NAME)`` is true for it.
    """
    pairs = sorted(tuple(d.split("=", 1)) if "=" in d else (d, "") for d in defines)
    defined = {name for name, _ in pairs}
    out_lines: list[str] = [GLSL_VERSION] + [f"#define {name} {value}".rstrip() for name, value in pairs]
    origin: list[tuple[str, int]] = [("<prelude>", 0)] * len(out_lines)
    included: set[Path] = set()

    def process(path: Path):
        if path in included:
            return
        included.add(path)
        stack: list[list[bool]] = []  # per open #if: [active now, some branch taken, parent active]
        for number, line in enumerate(path.read_text().splitlines(), start=1):
            where = f"{path.name}:{number}"
            active = all(frame[0] for frame in stack)
            match = _DIRECTIVE.match(line)
            directive, argument = (match.group(1), match.group(2)) if match else (None, "")
            if directive in ("if", "ifdef", "ifndef"):
                if directive == "if":
                    value = active and _evaluate(argument, defined, where)
                else:
                    value = active and ((argument in defined) == (directive == "ifdef"))
                stack.append([value, value, active])
            elif directive == "elif":
                if not stack:
                    raise ShaderError(f"{where}: #elif without #if")
                frame = stack[-1]
                value = frame[2] and not frame[1] and _evaluate(argument, defined, where)
                frame[0] = value
                frame[1] = frame[1] or value
            elif directive == "else":
                if not stack:
                    raise ShaderError(f"{where}: #else without #if")
                frame = stack[-1]
                frame[0] = frame[2] and not frame[1]
                frame[1] = True
            elif directive == "endif":
                if not stack:
                    raise ShaderError(f"{where}: #endif without #if")
                stack.pop()
            elif not active:
                continue
            elif directive == "include":
                include = _INCLUDE.match(argument)
                if not include:
                    raise ShaderError(f'{where}: expected #include "file.glsl"')
                process(_search(include.group(1), (path.parent,) + tuple(search_dirs)))
            elif directive == "error":
                raise ShaderError(f"{where}: #error {argument} (defines: {', '.join(sorted(defined))})")
            elif directive == "define":
                defined.add(argument.split()[0] if argument else "")
                out_lines.append(line)
                origin.append((path.name, number))
            elif directive == "version":
                raise ShaderError(f"{where}: #version is added by programs.py")
            else:
                out_lines.append(line)
                origin.append((path.name, number))
        if stack:
            raise ShaderError(f"{path.name}: unterminated #if")

    process(_search(stage, tuple(search_dirs)))
    return ShaderSource("\n".join(out_lines) + "\n", origin)


_DRIVER_LINE = re.compile(r"\b0:(\d+)\(")


def _explain(error: Exception, sources: dict[str, ShaderSource]) -> str:
    """The driver's message with its line numbers mapped back to file:line."""
    message = str(error)
    notes = []
    for stage, source in sources.items():
        for line in sorted({int(n) for n in _DRIVER_LINE.findall(message)}):
            notes.append(f"{stage} line {line} = {source.describe_line(line)}")
    return message + ("\n" + "\n".join(notes) if notes else "")


class ProgramCache:
    """Compiled programs keyed by (vertex stage, fragment stage, sorted defines).

    Parameters
    ----------
    ctx : moderngl.Context
    search_dirs : folders searched for stages and includes (the viewer's shaders first).
    """

    def __init__(self, ctx, search_dirs: tuple[Path, ...] = (SHADER_DIR,)):
        self.ctx = ctx
        self.search_dirs = tuple(search_dirs)
        self._programs: dict[tuple, object] = {}
        self.sources: dict[tuple, dict[str, ShaderSource]] = {}

    def __len__(self) -> int:
        return len(self._programs)

    def get(self, vertex: str, fragment: str, defines) -> object:
        """The program for the stages and defines, compiled on first use."""
        key = (vertex, fragment, tuple(sorted(defines)))
        program = self._programs.get(key)
        if program is None:
            sources = {"vertex": build_source(vertex, key[2], self.search_dirs),
                       "fragment": build_source(fragment, key[2], self.search_dirs)}
            try:
                program = self.ctx.program(vertex_shader=sources["vertex"].text,
                                           fragment_shader=sources["fragment"].text)
            except Exception as error:  # moderngl raises its own Error type with the driver log
                raise ShaderError(f"{vertex}+{fragment} with {', '.join(key[2]) or 'no defines'}: "
                                  f"{_explain(error, sources)}") from error
            self._programs[key] = program
            self.sources[key] = sources
        return program

    def release(self) -> None:
        for program in self._programs.values():
            program.release()
        self._programs.clear()
        self.sources.clear()
