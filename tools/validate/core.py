"""Core glTF structure and USD stages checked by ``burnish validate`` with the loaders' own code.

The schema and the spec's rules (:mod:`burnish.tools.validate`) say whether the extension is
used correctly; whether the asset can be *loaded* (accessors inside their buffer views,
buffer views inside buffers, buffers as long as their ``byteLength``, indices in range, node
graphs without cycles or shared children, dangling node/mesh/material/camera/light indices,
images that decode, cameras with a field of view, lights with a non-negative intensity,
affine matrices, quaternions with a length, the per-asset budget, files inside the asset's
folder) is decided by the loader. So that "0 errors" means every burnish tool can load the
file, this module runs the loader itself on the document the validator already parsed
(:func:`burnish.scene.gltf.load_document`, the loader after its JSON checks, so nothing is
parsed or schema-checked twice) and reports its refusal as an error diagnostic with the same
JSON pointer and message. The loader stops at its first refusal, so this adds at most one
error per file, and only when the validator's own checks found none.
"""

from __future__ import annotations

from pathlib import Path

from burnish.tools.validate.report import Diagnostic, ERROR


def _diagnostic(error, file: str, named: str | None = None) -> Diagnostic:
    pointer = getattr(error, "pointer", None)
    detail = getattr(error, "detail", None)
    if detail is None:   # not raised through Document.fail: strip the "FILE: " the loader put first
        text, named = str(error), named or file
        detail, pointer = (text[len(named) + 2:] if text.startswith(f"{named}: ") else text), ""
    return Diagnostic(ERROR, file, pointer or "", f"{detail} (the loader refuses it)")


def gltf_loader_diagnostics(document, *, file: str, glb_bin: bytes | None = None) -> list[Diagnostic]:
    """The glTF loader's refusal of a validated document, as an error (``[]`` if it loads).

    ``file`` is the path the asset was read from (its folder is where URIs resolve).
    """
    from burnish.scene.errors import SceneError
    from burnish.scene.gltf import load_document

    try:
        load_document(document, file=file, folder=Path(file).parent, glb_bin=glb_bin)
    except SceneError as error:
        return [_diagnostic(error, file)]
    return []


def usd_loader_diagnostics(path: Path, *, file: str, opened=None) -> list[Diagnostic]:
    """The USD loader's refusal of a stage, as an error (``[]`` if it loads).

    ``opened`` is the (stage, budget) the validator opened with the loader's own rule; the
    loader reads that stage instead of opening it again, and does not run the extension's
    schema a second time (the validator did, and found no error, or this is not called).
    """
    from burnish.scene.errors import SceneError
    from burnish.scene.usd import StageReader

    try:
        StageReader(path, opened=opened, extensions_checked=opened is not None).scene()
    except SceneError as error:
        return [_diagnostic(error, file, str(path))]
    return []
