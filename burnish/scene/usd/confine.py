"""USD stages opened under the rule of :mod:`burnish.scene.confine`: every layer and texture checked.

usd-core's Python API cannot install a resolver of its own (an ArResolver subclass is a C++
plugin), so the stage is confined by checking every composition arc *before* USD opens the
layer it names, the way the resolver would see it:

1. the root layer is checked (inside its own folder: always true; a regular file; its size
   charged to the asset's budget) and opened alone, as an ``Sdf.Layer``, which composes nothing;
2. every asset path that layer names for composition (sublayers, references and payloads,
   variants included: ``Sdf.Layer.GetCompositionAssetDependencies``; value clips' asset and
   manifest paths from the ``clips`` metadata) is anchored and resolved with the resolver's
   own ``CreateIdentifier``/``Resolve``, checked with :func:`~burnish.scene.confine.check_file`
   against the *root* layer's folder (plus ``--allow-dir`` folders), and only then opened, and
   so on breadth first; a path that does not resolve, a variable expression (```…```) and a
   clip template (which names files by pattern) are refused;
3. the stage is composed from those already-open layers, and afterwards every layer the stage
   uses is checked again (a second line of defence: if USD found a layer some other way, the
   stage is refused before anything is drawn or copied).

Textures (``UsdUVTexture.inputs:file``) are checked by :func:`check_texture` before a byte is
read; a texture inside a ``.usdz`` is allowed when the package is.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..confine import Budget, ConfinementError, check_file, file_size

EXPRESSION_QUOTE = "`"     # Sdf variable expressions: `"${NAME}.usda"`


def outer_file(asset: str) -> str:
    """``/x/pkg.usdz`` for ``/x/pkg.usdz[inner/tex.png]``; the path itself otherwise."""
    if asset.endswith("]") and "[" in asset:
        from pxr import Ar

        return Ar.SplitPackageRelativePathOuter(asset)[0]
    return asset


def check_texture(resolved: str, authored: str, folder: Path) -> str:
    """``resolved`` (the resolver's path for a texture) if the rule allows it; else :class:`ConfinementError`."""
    check_file(outer_file(resolved), folder, name=f"texture @{authored}@")
    return resolved


def _clip_assets(layer) -> list[tuple[str, str]]:
    """(asset path, what) for every value clip a layer's prims name; templates are refused."""
    from pxr import Sdf

    found: list[tuple[str, str]] = []
    problems: list[str] = []

    def visit(path):
        spec = layer.GetObjectAtPath(path)
        if not isinstance(spec, Sdf.PrimSpec):
            return
        sets = dict(spec.GetInfo("clips")) if spec.HasInfo("clips") else {}
        for name, clip in sets.items():
            clip = dict(clip)
            if "templateAssetPath" in clip:
                problems.append(f"<{path}> clip set {name!r} names its files by a template, which is refused "
                                "(allowed: explicit assetPaths)")
            for asset in clip.get("assetPaths", ()):
                found.append((asset.path, f"a value clip of <{path}>"))
            if "manifestAssetPath" in clip:
                found.append((clip["manifestAssetPath"].path, f"the clip manifest of <{path}>"))
        for key in ("clipTemplateAssetPath",):
            if spec.HasInfo(key):
                problems.append(f"<{path}> names clip files by a template, which is refused")
        if spec.HasInfo("clipAssetPaths"):
            found.extend((asset.path, f"a value clip of <{path}>") for asset in spec.GetInfo("clipAssetPaths"))

    layer.Traverse(Sdf.Path.absoluteRootPath, visit)
    if problems:
        raise ConfinementError(problems[0])
    return found


def open_confined_stage(path: Path, file: str, budget: Budget):
    """Open the stage at ``path`` with every layer checked first (module docstring); ``file`` names it.

    Returns
    -------
    Usd.Stage

    Raises
    ------
    ConfinementError
        A layer outside the allowed folders, not a regular file, missing, over the budget, or
        named by an expression or template. The message names the asset path as authored and
        the layer that names it, never the refused file's contents.
    RuntimeError
        A layer that USD cannot parse (the caller turns it into its own error).
    """
    from pxr import Ar, Sdf, Tf, Usd

    folder = Path(path).resolve().parent
    resolver = Ar.GetResolver()
    root = str(check_file(path, folder, name=file))
    layers: dict[str, object] = {}
    pending: list[tuple[str, str]] = [(root, file)]
    while pending:
        resolved, name = pending.pop(0)
        if resolved in layers:
            continue
        outer = check_file(outer_file(resolved), folder, name=name)
        if outer_file(resolved) == resolved:
            budget.charge(file_size(outer), f"layer {name}")
        try:
            layer = Sdf.Layer.FindOrOpen(resolved)
        except Tf.ErrorException as error:
            raise RuntimeError(f"{name}: {_last_line(str(error))}") from None
        if layer is None:
            raise RuntimeError(f"{name}: USD cannot open the layer")
        layers[resolved] = layer
        anchor = Ar.ResolvedPath(layer.resolvedPath.GetPathString())
        where = "the stage" if resolved == root else f"layer {os.path.basename(resolved)}"
        arcs = [(asset, "a sublayer, reference or payload") for asset in layer.GetCompositionAssetDependencies()]
        for asset, what in arcs + _clip_assets(layer):
            label = f"@{asset}@ ({what} in {where})"
            if asset.startswith(EXPRESSION_QUOTE):
                raise ConfinementError(f"{label} is a variable expression, which is refused (allowed: plain paths)")
            target = str(resolver.Resolve(resolver.CreateIdentifier(asset, anchor)))
            if not target:
                raise ConfinementError(f"{label} does not resolve (file not found)")
            check_file(outer_file(target), folder, name=label)
            pending.append((target, label))
    try:
        stage = Usd.Stage.Open(layers[root])
    except Tf.ErrorException as error:
        raise RuntimeError(_last_line(str(error))) from None
    if stage is None:
        raise RuntimeError("USD cannot open the stage")
    for layer in stage.GetUsedLayers():
        if layer.anonymous or not layer.realPath:
            continue
        check_file(outer_file(layer.realPath), folder, name=f"layer @{layer.identifier}@")
    return stage


def _last_line(text: str) -> str:
    """The message of a Tf error, without the C++ function and source location lines around it."""
    lines = [line.strip() for line in text.strip().splitlines() if line.strip().strip("'")]
    return lines[-1].strip("'") if lines else "unknown error"
