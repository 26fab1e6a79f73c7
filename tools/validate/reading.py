"""Reading what ``burnish validate`` is given: the GLB container byte by byte, UTF-8 JSON, and which kind of file it is.

Inputs are ``.gltf`` and ``.glb`` files and bare JSON files holding one material or one extension
object, as in ``schema/examples``; USD stages go to :mod:`burnish.tools.usd.validate`.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from pathlib import Path

from burnish.errors import UsageError
from burnish.tools.validate.report import ERROR, EXTENSION, Diagnostic
from burnish.tools.validate.values import loads


# USD stages: ``burnish validate`` hands these to ``burnish.tools.usd.validate`` (usd-core).
USD_SUFFIXES = (".usda", ".usdc", ".usd", ".usdz")

# Input kinds. "auto" picks one from the file name and contents (see detect_kind).
KINDS = ("auto", "gltf", "glb", "material", "extension")

# Top-level keys of a core glTF 2.0 material; any of them marks a bare JSON file
# as a material rather than an extension object.
CORE_MATERIAL_KEYS = frozenset({
    "name", "pbrMetallicRoughness", "normalTexture", "occlusionTexture", "emissiveTexture",
    "emissiveFactor", "alphaMode", "alphaCutoff", "doubleSided",
})

# GLB container layout, glTF 2.0 specification §4.4 "Binary glTF Layout".
GLB_MAGIC = b"glTF"
GLB_VERSION = 2
GLB_HEADER_BYTES = 12          # uint32 magic, uint32 version, uint32 length
GLB_CHUNK_HEADER_BYTES = 8     # uint32 chunkLength, uint32 chunkType
GLB_ALIGNMENT = 4              # every chunk starts and ends on a 4-byte boundary
GLB_CHUNK_JSON = 0x4E4F534A    # "JSON" read as a little-endian uint32
GLB_CHUNK_BIN = 0x004E4942     # "BIN\0" read as a little-endian uint32
UTF8_BOM = b"\xef\xbb\xbf"


class GlbError(Exception):
    """A GLB container problem at a byte offset."""

    def __init__(self, offset: int, message: str):
        super().__init__(f"byte offset {offset}: {message}")
        self.offset = offset


@dataclass
class GlbChunks:
    """What :func:`parse_glb` found.

    Attributes
    ----------
    json_offset : int
        Byte offset of the JSON chunk's data in the file.
    json_bytes : bytes
        The JSON chunk's data (padding included).
    bin_length : int or None
        Declared length of the BIN chunk; None when there is none.
    bin_offset : int or None
        Byte offset of the BIN chunk's data in the file; None when there is none.
        The data may be shorter than ``bin_length`` when the file is truncated.
    problems : list of GlbError
        Container problems that still leave the JSON readable.
    """

    json_offset: int
    json_bytes: bytes
    bin_length: int | None
    problems: list[GlbError]
    bin_offset: int | None = None


def parse_glb(data: bytes) -> GlbChunks:
    """Split a GLB file into its chunks (glTF 2.0 §4.4 "Binary glTF Layout").

    Raises :class:`GlbError` when no JSON can be read (truncated header, wrong
    magic or version, a missing or truncated JSON chunk). Problems that leave
    the JSON readable (header length against file size, chunk alignment, a
    truncated BIN chunk, chunk order) come back in ``problems``.
    """
    problems: list[GlbError] = []
    if len(data) < GLB_HEADER_BYTES:
        raise GlbError(len(data), f"file ends inside the {GLB_HEADER_BYTES}-byte GLB header (truncated)")
    magic = data[:4]
    version, length = struct.unpack_from("<II", data, 4)
    if magic != GLB_MAGIC:
        raise GlbError(0, f"not a GLB file: magic is {magic!r}, expected b'glTF'")
    if version != GLB_VERSION:
        raise GlbError(4, f"GLB version {version} is not supported (allowed: {GLB_VERSION})")
    end = len(data)
    if length > len(data):
        problems.append(GlbError(len(data), f"file ends here but the GLB header declares {length} bytes "
                                            "(truncated)"))
    elif length < len(data):
        problems.append(GlbError(length, f"{len(data) - length} bytes after the {length} bytes that the "
                                         "GLB header declares"))
        end = length

    json_chunk = None
    bin_length = bin_offset = None
    offset, index = GLB_HEADER_BYTES, 0
    while offset < end:
        if end - offset < GLB_CHUNK_HEADER_BYTES:
            error = GlbError(offset, "file ends inside a chunk header (truncated)")
            if index == 0:
                raise error
            problems.append(error)
            break
        chunk_length, chunk_type = struct.unpack_from("<II", data, offset)
        start = offset + GLB_CHUNK_HEADER_BYTES
        name = {GLB_CHUNK_JSON: "JSON", GLB_CHUNK_BIN: "BIN"}.get(chunk_type, f"0x{chunk_type:08X}")
        if index == 0 and chunk_type != GLB_CHUNK_JSON:
            raise GlbError(offset, f"the first chunk is {name}, expected JSON")
        if index > 0 and chunk_type == GLB_CHUNK_JSON:
            problems.append(GlbError(offset, "a second JSON chunk (only the first is read)"))
        if chunk_type == GLB_CHUNK_BIN:
            if index != 1:
                problems.append(GlbError(offset, "the BIN chunk must be the second chunk"))
            elif bin_length is None:
                bin_length, bin_offset = chunk_length, start
        if chunk_length % GLB_ALIGNMENT:
            problems.append(GlbError(offset, f"{name} chunk length {chunk_length} is not a multiple of "
                                             f"{GLB_ALIGNMENT}"))
        if start + chunk_length > end:
            error = GlbError(offset, f"{name} chunk declares {chunk_length} bytes but only {end - start} "
                                     "remain (truncated)")
            if index == 0:
                raise error
            problems.append(error)
            break
        if index == 0:
            json_chunk = (start, data[start:start + chunk_length])
        # Chunks of unknown types are skipped, as the GLB layout asks of readers.
        offset, index = start + chunk_length, index + 1
    if json_chunk is None:
        raise GlbError(GLB_HEADER_BYTES, "the GLB has no JSON chunk")
    return GlbChunks(json_chunk[0], json_chunk[1], bin_length, problems, bin_offset)


@dataclass
class Container:
    """A glTF file split by :func:`read_container`.

    Attributes
    ----------
    kind : "glb" or "gltf"
    document : the parsed JSON, or None when it does not parse (``diagnostics`` say why)
    diagnostics : list of Diagnostic from decoding the JSON (a byte-order mark, bad UTF-8, bad JSON)
    glb_bin : bytes or None
        The GLB's BIN chunk data as stored (shorter than ``bin_length`` in a truncated file).
    bin_length : int or None
        The BIN chunk's declared length; None for a .gltf or a GLB without one.
    """

    kind: str
    document: object
    diagnostics: list
    glb_bin: bytes | None = None
    bin_length: int | None = None


def read_container(data: bytes, path: Path, file: str) -> Container:
    """Split a .gltf or .glb file's bytes into its JSON document and BIN chunk: the one reader of
    the container for the scene loader, ``burnish material`` and the USD converter.

    A file named .glb, or starting with the GLB magic, is read as GLB (glTF 2.0 §4.4). Raises
    :class:`GlbError` when the GLB's JSON cannot be reached or its layout is broken (the first of
    :attr:`GlbChunks.problems`); callers wrap it in their own error with the file name.
    ``burnish validate`` reads GLBs itself with :func:`parse_glb`, to report every problem.
    """
    if path.suffix.lower() != ".glb" and not data.startswith(GLB_MAGIC):
        document, diagnostics = decode_json(data, file)
        return Container("gltf", document, diagnostics)
    chunks = parse_glb(data)
    if chunks.problems:
        raise chunks.problems[0]
    document, diagnostics = decode_json(chunks.json_bytes, file, chunks.json_offset)
    glb_bin = None
    if chunks.bin_offset is not None:
        glb_bin = data[chunks.bin_offset:chunks.bin_offset + chunks.bin_length]
    return Container("glb", document, diagnostics, glb_bin, chunks.bin_length)


def decode_json(data: bytes, file: str, base_offset: int = 0):
    """Parse UTF-8 JSON bytes; returns ``(document or None, diagnostics)``."""
    diagnostics = []
    if data.startswith(UTF8_BOM):
        diagnostics.append(Diagnostic(ERROR, file, "", f"byte offset {base_offset}: the JSON starts with "
                                                       "a UTF-8 byte-order mark, which glTF forbids"))
        data, base_offset = data[len(UTF8_BOM):], base_offset + len(UTF8_BOM)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        diagnostics.append(Diagnostic(ERROR, file, "", f"byte offset {base_offset + error.start}: "
                                                       "the JSON is not valid UTF-8"))
        return None, diagnostics
    try:
        return loads(text), diagnostics
    except json.JSONDecodeError as error:
        offset = base_offset + len(text[:error.pos].encode("utf-8"))
        diagnostics.append(Diagnostic(ERROR, file, "", f"byte offset {offset} (line {error.lineno}, "
                                                       f"column {error.colno}): invalid JSON: {error.msg}"))
    except RecursionError:
        diagnostics.append(Diagnostic(ERROR, file, "", "the JSON is nested too deeply to read"))
    except ValueError as error:  # e.g. an integer literal longer than Python's digit limit
        diagnostics.append(Diagnostic(ERROR, file, "", f"invalid JSON: {error}"))
    return None, diagnostics


def detect_kind(path: Path, data: bytes, document=None) -> str:
    """Pick how to read a file when ``--as auto``.

    ``.glb``, or any file starting with the GLB magic: GLB. ``.gltf``: glTF JSON.
    Other JSON: a glTF document if it has ``asset``; a material if it has a
    core material property or an ``extensions`` object holding the extension;
    else one extension object.
    """
    suffix = path.suffix.lower()
    if suffix == ".glb" or data.startswith(GLB_MAGIC):
        return "glb"
    if suffix == ".gltf":
        return "gltf"
    if isinstance(document, dict):
        if "asset" in document:
            return "gltf"
        extensions = document.get("extensions")
        if CORE_MATERIAL_KEYS & document.keys() or (isinstance(extensions, dict) and EXTENSION in extensions):
            return "material"
    return "extension"


def read_bytes(path: Path) -> bytes:
    """The file's bytes; :class:`UsageError` (exit 2) if it cannot be read."""
    try:
        return path.read_bytes()
    except IsADirectoryError:
        raise UsageError(f"cannot read {path}: it is a directory") from None
    except OSError as error:
        raise UsageError(f"cannot read {path}: {error.strerror or error}") from None
