"""Every check of one file, in order: reading, schema and rules, the loader's own checks, the scratch maps' pixels.

:func:`validate_path` and :func:`validate_bytes` are what ``burnish validate`` and the other
commands call; each problem is a :class:`~burnish.tools.validate.report.Diagnostic` whose text
form is ``FILE: /json/pointer: message (allowed: ...)``.
"""

from __future__ import annotations

from pathlib import Path

from burnish.errors import UsageError
from burnish.tools.validate.reading import KINDS, GlbError, decode_json, detect_kind, parse_glb, read_bytes
from burnish.tools.validate.report import ERROR, Diagnostic, has_errors
from burnish.tools.validate.rules import validate_json


def validate_bytes(data: bytes, *, file: str, kind: str = "auto") -> list[Diagnostic]:
    """Validate a file's contents; ``file`` names it in the diagnostics and picks the kind."""
    if kind not in KINDS:
        raise UsageError(f"unknown input kind {kind!r} (allowed: {', '.join(KINDS)})")
    path = Path(file)
    if kind == "auto" and detect_kind(path, data) == "glb":
        kind = "glb"
    if kind == "glb":
        try:
            chunks = parse_glb(data)
        except GlbError as error:
            return [Diagnostic(ERROR, file, "", str(error))]
        diagnostics = [Diagnostic(ERROR, file, "", str(problem)) for problem in chunks.problems]
        document, decode_problems = decode_json(chunks.json_bytes, file, chunks.json_offset)
        diagnostics += decode_problems
        if document is None:
            return diagnostics
        diagnostics += validate_json(document, file=file, kind="glb", bin_chunk_bytes=chunks.bin_length)
        bin_chunk = None if chunks.bin_offset is None else data[chunks.bin_offset:chunks.bin_offset + chunks.bin_length]
        if not has_errors(diagnostics):   # the loader's own checks (tools/validate_core.py)
            from burnish.tools.validate.core import gltf_loader_diagnostics

            diagnostics += gltf_loader_diagnostics(document, file=file, glb_bin=bin_chunk)
        return diagnostics + scratch_map_warnings(document, file=file, kind="glb", glb_bin=bin_chunk,
                                                  diagnostics=diagnostics)
    document, diagnostics = decode_json(data, file)
    if document is None:
        return diagnostics
    if kind == "auto":
        kind = detect_kind(path, data, document)
    diagnostics += validate_json(document, file=file, kind=kind)
    if kind == "gltf" and not has_errors(diagnostics):   # the loader's own checks (tools/validate_core.py)
        from burnish.tools.validate.core import gltf_loader_diagnostics

        diagnostics += gltf_loader_diagnostics(document, file=file)
    return diagnostics + scratch_map_warnings(document, file=file, kind=kind, diagnostics=diagnostics)


def scratch_map_warnings(document, **context) -> list[Diagnostic]:
    """The scratch maps' pixels checked (burnish.tools.validate.traps); here, not in validate_json,
    so that the loader, which decodes them anyway, does not decode them twice."""
    from burnish.tools.validate.traps import scratch_map_warnings as check

    return check(document, **context)


def validate_path(path: Path | str, *, kind: str = "auto") -> list[Diagnostic]:
    """Read and validate one file.

    Raises
    ------
    UsageError
        The file does not exist or cannot be read (the command exits with 2).
    """
    path = Path(path)
    return validate_bytes(read_bytes(path), file=str(path), kind=kind)
