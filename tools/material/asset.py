"""A glTF or GLB asset held in memory for editing, with every byte of its data kept.

:class:`Asset` reads a ``.gltf`` (with its external buffers and images) or a ``.glb``, lets a
tool append new binary data (accessors, images) and writes the result. What is already in the
asset is never rewritten: a GLB's BIN chunk keeps its bytes as a prefix and only grows at the
end; a ``.gltf`` keeps its buffers and images as they are (copied beside the output when the
output goes to another folder) and new data goes into one new buffer file,
``<output stem>.added.bin``. The JSON is re-serialised (key order kept, numbers as Python
writes them: every double round-trips).

Used by ``burnish material`` and ``burnish tangents`` (:mod:`burnish.tools.material.edit`).
"""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path
from urllib.parse import unquote

import numpy as np

from burnish.errors import UsageError
from burnish.tools.validate.reading import (GLB_CHUNK_BIN, GLB_CHUNK_JSON, GLB_MAGIC, GLB_VERSION, GlbError,
                                            read_container)
from burnish.tools.validate.report import ERROR
from burnish.tools.validate.values import find_non_finite

ALIGN = 4                       # glTF 2.0 §3.6.2.4: accessor data aligned to 4 bytes suffices for all types
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
FLOAT, UNSIGNED_SHORT, UNSIGNED_INT = 5126, 5123, 5125
ADDED_SUFFIX = ".added.bin"


class Asset:
    """One glTF document and its binary data.

    Attributes
    ----------
    path : Path
        Where it was read from (relative URIs resolve against its folder).
    json : dict
        The parsed glTF JSON, edited in place by the tools.
    is_glb : bool
    glb_bin : bytearray or None
        A GLB's BIN chunk (buffer 0); new data is appended to it.
    """

    def __init__(self, path: Path, document: dict, *, glb_bin: bytes | None, is_glb: bool):
        self.path, self.json, self.is_glb = Path(path), document, is_glb
        self.glb_bin = bytearray(glb_bin) if glb_bin is not None else (bytearray() if is_glb else None)
        self.added = bytearray()              # .gltf only: the new buffer's bytes
        self._added_buffer: int | None = None
        self._added_files: dict[str, bytes] = {}   # .gltf only: new image files, uri -> bytes

    # ------------------------------------------------------------------ reading

    @classmethod
    def read(cls, path: str | Path) -> "Asset":
        """Read a ``.gltf`` or ``.glb``; UsageError when it is no readable glTF JSON."""
        path = Path(path)
        try:
            data = path.read_bytes()
        except OSError as error:
            raise UsageError(f"cannot read {path}: {error.strerror or error}") from None
        return cls.from_bytes(data, path)

    @classmethod
    def from_bytes(cls, data: bytes, path: Path) -> "Asset":
        file = str(path)
        try:
            container = read_container(data, path, file)
        except GlbError as error:
            raise UsageError(f"{file}: {error}") from None
        document, problems, glb_bin = container.document, container.diagnostics, container.glb_bin
        is_glb = container.kind == "glb"
        errors = [p for p in problems if p.severity == ERROR]
        if document is None or errors:
            raise UsageError(errors[0].format() if errors else f"{file}: not glTF JSON")
        if not isinstance(document, dict) or not isinstance(document.get("asset"), dict):
            raise UsageError(f"{file}: not a glTF document (no \"asset\" object)")
        bad = find_non_finite(document)
        if bad:
            raise UsageError(f"{file}: {bad[0][0]}: {bad[0][1].text} is not a finite number; "
                             f"fix it first (`burnish validate {file}` lists every problem)")
        return cls(path, document, glb_bin=glb_bin, is_glb=is_glb)

    def scene_document(self):
        """A :class:`burnish.scene.document.Document` over the JSON, for decoding accessors."""
        from burnish.scene.document import Document

        return Document(self.json, file=str(self.path), folder=self.path.parent,
                        glb_bin=bytes(self.glb_bin) if self.is_glb else None)

    def array(self, name: str) -> list:
        """Top-level array ``name``, created when absent."""
        return self.json.setdefault(name, [])

    # ------------------------------------------------------------------ appending

    def _buffer_for_new_data(self) -> tuple[int, bytearray]:
        buffers = self.array("buffers")
        if self.is_glb:
            if buffers and "uri" in buffers[0]:
                raise UsageError(f"{self.path}: buffer 0 of this GLB is an external file, so new data has no "
                                 "BIN chunk to go to (pack it first: gltf-transform copy IN.gltf OUT.glb)")
            if not buffers:
                buffers.append({"byteLength": 0})
            return 0, self.glb_bin
        if self._added_buffer is None:
            buffers.append({"byteLength": 0, "uri": "(set when written)"})
            self._added_buffer = len(buffers) - 1
        return self._added_buffer, self.added

    def add_view(self, data: bytes, target: int | None = None) -> int:
        """Append ``data`` as a new bufferView (4-byte aligned); returns its index."""
        index, store = self._buffer_for_new_data()
        store += b"\0" * (-len(store) % ALIGN)
        view = {"buffer": index, "byteOffset": len(store), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        store += data
        self.array("buffers")[index]["byteLength"] = len(store)
        views = self.array("bufferViews")
        views.append(view)
        return len(views) - 1

    def add_accessor(self, array: np.ndarray, *, component_type: int | None = None, normalized: bool = False,
                     target: int | None = ARRAY_BUFFER, bounds: bool = False) -> int:
        """Append ``array`` ((N,) or (N, C)) as a new accessor; returns its index.

        ``component_type`` defaults from the dtype (float32, uint16, uint32); with another one,
        ``array`` must already hold that type's values (e.g. uint8 for UNSIGNED_BYTE).
        """
        array = np.ascontiguousarray(array)
        width = 1 if array.ndim == 1 else array.shape[1]
        if component_type is None:
            component_type = {np.dtype(np.float32): FLOAT, np.dtype(np.uint16): UNSIGNED_SHORT,
                              np.dtype(np.uint32): UNSIGNED_INT}[array.dtype]
        data = array.astype(array.dtype.newbyteorder("<"), copy=False).tobytes()
        accessor = {"bufferView": self.add_view(data, target), "componentType": component_type,
                    "count": int(array.shape[0]), "type": {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}[width]}
        if normalized:
            accessor["normalized"] = True
        if bounds:
            flat = array.reshape(len(array), -1)
            accessor["min"] = [_json_number(x) for x in flat.min(axis=0)]
            accessor["max"] = [_json_number(x) for x in flat.max(axis=0)]
        accessors = self.array("accessors")
        accessors.append(accessor)
        return len(accessors) - 1

    def add_image(self, png: bytes, name: str) -> int:
        """A PNG image: embedded in a GLB's BIN chunk, or a new file beside a ``.gltf``."""
        image: dict = {"name": name, "mimeType": "image/png"}
        if self.is_glb:
            image["bufferView"] = self.add_view(png)
        else:
            image["uri"] = f"(set when written):{name}"
            self._added_files[image["uri"]] = png
        images = self.array("images")
        images.append(image)
        return len(images) - 1

    def use_extension(self, name: str) -> None:
        used = self.array("extensionsUsed")
        if name not in used:
            used.append(name)

    # ------------------------------------------------------------------ writing

    def write(self, out: str | Path) -> list[Path]:
        """Write the asset to ``out`` (.gltf or .glb, the same kind as read); returns the files written."""
        out = Path(out)
        if (out.suffix.lower() == ".glb") != self.is_glb:
            kind = "a GLB" if self.is_glb else "a .gltf"
            raise UsageError(f"{out}: the input is {kind}; write the same kind (to change it, run "
                             "gltf-transform copy on the result)")
        out.parent.mkdir(parents=True, exist_ok=True)
        if self.is_glb:
            out.write_bytes(self._glb_bytes())
            return [out]
        written, new_uris = [], set()
        stem = out.name[: -len(out.suffix)] if out.suffix else out.name
        for image in self.array("images") if self._added_files else []:
            uri = image.get("uri", "")
            if uri in self._added_files:
                image["uri"] = f"{stem}-{image['name']}.png"
                (out.parent / image["uri"]).write_bytes(self._added_files[uri])
                new_uris.add(image["uri"])
                written.append(out.parent / image["uri"])
        self._added_files.clear()
        if self._added_buffer is not None:
            buffer = self.array("buffers")[self._added_buffer]
            buffer["uri"] = stem + ADDED_SUFFIX
            (out.parent / buffer["uri"]).write_bytes(bytes(self.added))
            new_uris.add(buffer["uri"])
            written.append(out.parent / buffer["uri"])
        written += self._copy_external_files(out.parent, new_uris)
        out.write_text(json.dumps(self.json, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
        return [out, *written]

    def _copy_external_files(self, folder: Path, new_uris: set[str]) -> list[Path]:
        """Buffers and images with relative URIs, copied beside the output when it is elsewhere."""
        from burnish.scene.uris import UriError, is_data_uri, resolve_path

        source = self.path.parent
        if folder.resolve() == source.resolve():
            return []
        copied = []
        added = set(new_uris)
        for name in ("buffers", "images"):
            for index, item in enumerate(self.json.get(name, [])):
                uri = item.get("uri") if isinstance(item, dict) else None
                if not isinstance(uri, str) or is_data_uri(uri) or uri in added:
                    continue
                try:
                    path = resolve_path(uri, source)
                except UriError as error:
                    raise UsageError(f"{self.path}: /{name}/{index}/uri: {error}") from None
                target = folder / unquote(uri)            # the same relative place beside the output
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(path, target)
                copied.append(target)
        return copied

    def _glb_bytes(self) -> bytes:
        json_chunk = json.dumps(self.json, separators=(",", ":"), ensure_ascii=False).encode("utf-8")
        json_chunk += b" " * (-len(json_chunk) % ALIGN)
        bin_chunk = bytes(self.glb_bin) + b"\0" * (-len(self.glb_bin) % ALIGN)
        total = 12 + 8 + len(json_chunk) + (8 + len(bin_chunk) if bin_chunk else 0)
        out = GLB_MAGIC + struct.pack("<II", GLB_VERSION, total)
        out += struct.pack("<II", len(json_chunk), GLB_CHUNK_JSON) + json_chunk
        if bin_chunk:
            out += struct.pack("<II", len(bin_chunk), GLB_CHUNK_BIN) + bin_chunk
        return out


def _json_number(value) -> float:
    return float(value)
