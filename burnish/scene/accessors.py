"""glTF buffers, buffer views and accessors decoded into numpy arrays, every byte range checked.

glTF 2.0 §3.6 (binary data storage). An accessor reads ``count`` elements of ``type`` (VEC3, …)
made of ``componentType`` components from a buffer view, ``byteStride`` bytes apart (tightly
packed when the view has no stride). Before a byte is read this module checks that

* the buffer holds ``byteLength`` bytes (a shorter file or BIN chunk is *truncated*);
* every buffer view lies inside its buffer;
* ``byteOffset + stride · (count − 1) + element size ≤ bufferView.byteLength``;
* sparse indices are increasing and below ``count``, and their values fit their views;
* float data are finite (NaN or Inf in vertex data would render as garbage).

Normalized integers map to floats by glTF 2.0 §3.11's table (the same for every accessor):
``c / (2^b − 1)`` for unsigned, ``max(c / (2^(b−1) − 1), −1)`` for signed components.
"""

from __future__ import annotations

import numpy as np

from burnish.tools.validate.values import pointer_join, preview

from .document import Document
from .confine import file_size
from .uris import UriError, is_data_uri, read_uri, resolve_path

BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT, UNSIGNED_INT, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126
COMPONENT_NAMES = {BYTE: "BYTE", UNSIGNED_BYTE: "UNSIGNED_BYTE", SHORT: "SHORT",
                   UNSIGNED_SHORT: "UNSIGNED_SHORT", UNSIGNED_INT: "UNSIGNED_INT", FLOAT: "FLOAT"}
COMPONENT_DTYPES = {BYTE: np.dtype("i1"), UNSIGNED_BYTE: np.dtype("u1"), SHORT: np.dtype("<i2"),
                    UNSIGNED_SHORT: np.dtype("<u2"), UNSIGNED_INT: np.dtype("<u4"), FLOAT: np.dtype("<f4")}
# Matrix types are listed so that they are recognised; vertex data never use them.
TYPE_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
INDEX_COMPONENTS = {UNSIGNED_BYTE: "UNSIGNED_BYTE", UNSIGNED_SHORT: "UNSIGNED_SHORT",
                    UNSIGNED_INT: "UNSIGNED_INT"}
# An accessor without a bufferView is zeros that the loader allocates itself, so its size is
# not bounded by the file: cap it (2^24 elements, 192 MiB as VEC3 float32, beyond any asset
# here) so that a one-line JSON cannot ask for terabytes. Many such accessors together are
# bounded by the asset's budget (burnish.scene.confine.MAX_DECODED_BYTES), charged per accessor.
MAX_ZERO_FILLED_ELEMENTS = 1 << 24


class Buffers:
    """Lazily loaded buffers and decoded accessors of one document (each decoded once)."""

    def __init__(self, doc: Document):
        self.doc = doc
        self._buffers: dict[int, memoryview] = {}
        self._accessors: dict[int, np.ndarray] = {}

    # ------------------------------------------------------------------ buffers

    def buffer(self, index: int) -> memoryview:
        """The first ``byteLength`` bytes of buffer ``index`` (a file, a data URI or the GLB BIN chunk)."""
        if index in self._buffers:
            return self._buffers[index]
        doc, pointer = self.doc, f"/buffers/{index}"
        buffer = doc.array("buffers")[index]
        length = doc.integer(buffer, "byteLength", pointer, minimum=1)
        if "uri" in buffer:
            uri = doc.string(buffer, "uri", pointer)
            doc.charge(pointer_join(pointer, "byteLength"), length, f"buffer {index}")
            try:
                if is_data_uri(uri):
                    data = read_uri(uri, doc.folder, limit=length + doc.budget.left)
                else:   # the file's size is checked against byteLength before a byte is read
                    size = file_size(resolve_path(uri, doc.folder))
                    if size < length:
                        doc.fail(pointer_join(pointer, "byteLength"),
                                 f"{length} bytes declared but {uri!r} holds {size} (truncated)")
                    data = read_uri(uri, doc.folder, limit=length, exact=length)
            except UriError as error:
                doc.fail(pointer_join(pointer, "uri"), str(error))
            source = "the data URI" if uri[:5].lower() == "data:" else repr(uri)
        elif index == 0 and doc.glb_bin is not None:
            data, source = doc.glb_bin, "the GLB's BIN chunk"
        else:
            where = "of a GLB may use the BIN chunk" if doc.glb_bin is not None else "may omit it, in a GLB"
            doc.fail(pointer, f'missing required property "uri" (only buffer 0 {where})')
        if len(data) < length:
            doc.fail(pointer_join(pointer, "byteLength"),
                     f"{length} bytes declared but {source} holds {len(data)} (truncated)")
        self._buffers[index] = view = memoryview(data)[:length]
        return view

    def buffer_view(self, index: int, pointer: str) -> tuple[memoryview, int | None]:
        """The bytes of buffer view ``index`` and its ``byteStride`` (None when tightly packed).

        ``pointer`` is where the view's index was read (for an out-of-range index).
        """
        doc = self.doc
        view = doc.element("bufferViews", index, pointer, "bufferView")
        where = f"/bufferViews/{index}"
        buffer_index = doc.index(view, "buffer", where, "buffers", "buffer", required=True)
        offset = doc.integer(view, "byteOffset", where, 0, minimum=0)
        length = doc.integer(view, "byteLength", where, minimum=1)
        stride = doc.integer(view, "byteStride", where, None, minimum=4, maximum=252) \
            if "byteStride" in view else None
        data = self.buffer(buffer_index)
        if offset + length > len(data):
            doc.fail(where, f"byteOffset {offset} + byteLength {length} = {offset + length} exceeds "
                            f"buffer {buffer_index} byteLength {len(data)}")
        return data[offset:offset + length], stride

    # ---------------------------------------------------------------- accessors

    def accessor(self, index: int, pointer: str, *, types: tuple[str, ...], what: str,
                 components: dict[int, str] | None = None) -> np.ndarray:
        """Decode accessor ``index`` to ``(count, n)`` values: float32, or the integer dtype for indices.

        Parameters
        ----------
        index : the accessor index, read at ``pointer`` (checked here).
        types : allowed ``type`` values, e.g. ``("VEC3",)``.
        what : what the accessor holds, for messages ("POSITION", "indices").
        components : allowed component types; None allows every type and returns float32
            (normalized integers mapped to [0, 1] or [-1, 1], other integers converted).
            Given (indices), the raw integers are returned as uint32.
        """
        doc = self.doc
        accessor = doc.element("accessors", index, pointer, "accessor")
        where = f"/accessors/{index}"
        kind = doc.string(accessor, "type", where, allowed=tuple(TYPE_COMPONENTS))
        if kind not in types:
            doc.fail(pointer_join(where, "type"), f'{preview(kind)} is not a type for {what} '
                                                  f'(allowed: {", ".join(types)})')
        component = doc.enum(accessor, "componentType", where, COMPONENT_NAMES)
        if components is not None and component not in components:
            allowed = ", ".join(f"{code} ({name})" for code, name in components.items())
            doc.fail(pointer_join(where, "componentType"),
                     f"{component} ({COMPONENT_NAMES[component]}) is not a component type for {what} "
                     f"(allowed: {allowed})")
        normalized = doc.boolean(accessor, "normalized", where, False)
        if normalized and component in (FLOAT, UNSIGNED_INT):
            doc.fail(pointer_join(where, "normalized"),
                     f"true is not allowed with componentType {component} ({COMPONENT_NAMES[component]}) "
                     "(allowed: normalized only on BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT)")
        count = doc.integer(accessor, "count", where, minimum=1)
        width = TYPE_COMPONENTS[kind]
        dtype = COMPONENT_DTYPES[component]

        cache_key = index if components is None else -1 - index
        if cache_key in self._accessors:
            return self._accessors[cache_key]
        # The raw elements and the float32 (or uint32) values made from them, reserved before either exists.
        doc.charge(pointer_join(where, "count"), count * width * (dtype.itemsize + 4), f"accessor {index}")
        if "bufferView" in accessor:
            raw = self._read(accessor, where, count, width, dtype)
        elif count > MAX_ZERO_FILLED_ELEMENTS:
            doc.fail(pointer_join(where, "count"), f"{count} elements without a bufferView is more than this "
                                                   f"loader allocates (allowed: 1 … {MAX_ZERO_FILLED_ELEMENTS})")
        else:
            raw = np.zeros((count, width), dtype)   # glTF 2.0 §3.6.2.1: no bufferView = zeros
        if "sparse" in accessor:
            raw = self._apply_sparse(accessor, where, raw, width, dtype)
        if components is not None:
            values = raw.astype(np.uint32)
        elif normalized:
            values = _normalize(raw)
        else:
            values = raw.astype(np.float32)
        if component == FLOAT:
            bad = ~np.isfinite(values)
            if bad.any():
                element = int(np.argwhere(bad)[0][0])
                text = "NaN" if np.isnan(values[element]).any() else "infinite"
                doc.fail(where, f"{what} element {element} is {text} "
                                "(allowed: finite numbers; NaN or Inf cannot be rendered)")
        self._accessors[cache_key] = values
        return values

    def _read(self, accessor: dict, where: str, count: int, width: int, dtype: np.dtype) -> np.ndarray:
        doc = self.doc
        view_index = accessor["bufferView"]
        data, view_stride = self.buffer_view(view_index, pointer_join(where, "bufferView"))
        offset = doc.integer(accessor, "byteOffset", where, 0, minimum=0)
        element = width * dtype.itemsize
        stride = view_stride or element
        if stride < element:
            doc.fail(f"/bufferViews/{view_index}/byteStride",
                     f"{stride} is less than the element size {element} of accessor {where.rsplit('/', 1)[1]} "
                     "(elements would overlap)")
        end = offset + stride * (count - 1) + element
        if end > len(data):
            doc.fail(where, f"byteOffset {offset} + stride {stride} × (count {count} − 1) + element size "
                            f"{element} = {end} exceeds bufferView {view_index} byteLength {len(data)}")
        # A strided view straight onto the bytes (no alignment needed), copied once.
        return np.ndarray((count, width), dtype, buffer=data, offset=offset,
                          strides=(stride, dtype.itemsize)).copy()

    def _apply_sparse(self, accessor: dict, where: str, raw: np.ndarray, width: int,
                      dtype: np.dtype) -> np.ndarray:
        """glTF 2.0 §3.6.2.3: overwrite ``count`` elements given by index/value arrays."""
        doc = self.doc
        pointer = pointer_join(where, "sparse")
        sparse = doc.obj(accessor, "sparse", where)
        count = doc.integer(sparse, "count", pointer, minimum=1)
        if count > len(raw):
            doc.fail(pointer_join(pointer, "count"),
                     f"{count} sparse elements but the accessor has only {len(raw)}")
        indices_pointer = pointer_join(pointer, "indices")
        indices_info = doc.obj(sparse, "indices", pointer, required=True)
        component = doc.enum(indices_info, "componentType", indices_pointer, INDEX_COMPONENTS)
        indices = self._sparse_array(indices_info, indices_pointer, count, 1,
                                     COMPONENT_DTYPES[component])[:, 0].astype(np.int64)
        if np.any(np.diff(indices) <= 0):
            position = int(np.argmax(np.diff(indices) <= 0)) + 1
            doc.fail(indices_pointer, f"index {indices[position]} at position {position} does not "
                                      "increase (sparse indices must strictly increase)")
        if indices[-1] >= len(raw):
            doc.fail(indices_pointer, f"index {indices[-1]} is not below the accessor count {len(raw)}")
        values_pointer = pointer_join(pointer, "values")
        values_info = doc.obj(sparse, "values", pointer, required=True)
        values = self._sparse_array(values_info, values_pointer, count, width, dtype)
        doc.charge(pointer_join(pointer, "count"), raw.nbytes, "the sparse accessor's copy")
        raw = raw.copy()
        raw[indices] = values
        return raw

    def _sparse_array(self, info: dict, pointer: str, count: int, width: int, dtype: np.dtype) -> np.ndarray:
        doc = self.doc
        view_index = doc.index(info, "bufferView", pointer, "bufferViews", "bufferView", required=True)
        data, _ = self.buffer_view(view_index, pointer_join(pointer, "bufferView"))
        offset = doc.integer(info, "byteOffset", pointer, 0, minimum=0)
        size = count * width * dtype.itemsize  # sparse arrays are tightly packed
        if offset + size > len(data):
            doc.fail(pointer, f"byteOffset {offset} + {count} × {width * dtype.itemsize} bytes = "
                              f"{offset + size} exceeds bufferView {view_index} byteLength {len(data)}")
        return np.frombuffer(data, dtype, count * width, offset).reshape(count, width)


def _normalize(raw: np.ndarray) -> np.ndarray:
    """Normalized integers to float32 (glTF 2.0 §3.11's normalized-integer table)."""
    info = np.iinfo(raw.dtype)
    values = raw.astype(np.float32) / np.float32(info.max)
    if info.min < 0:
        values = np.maximum(values, np.float32(-1.0))  # the most negative code also means −1
    return values
