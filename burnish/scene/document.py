"""Typed reading of a parsed glTF JSON document, every failure named by its JSON pointer.

The loader never indexes the JSON directly: each value is read through :class:`Document`,
which checks its type and range and raises :class:`SceneError` with
``FILE: /json/pointer: message`` otherwise, so a malformed asset can fail only with a
message, never with a ``KeyError`` or a ``TypeError``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import NoReturn

from burnish.tools.validate.values import index_message, pointer_join, preview

from .confine import Budget
from .errors import SceneError

MISSING = object()             # default for a required property


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _is_finite(value) -> bool:
    """A finite number; an integer beyond float64's range (a 400-digit literal) is not."""
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def _is_integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _bound(value: float) -> str:
    """``0.0`` → ``0``, ``1.5707963267948966`` → ``1.5708`` for a message."""
    return preview(round(value, 4) if isinstance(value, float) else value)


class Document:
    """A glTF document (a ``.gltf`` file or a GLB's JSON chunk) with pointer-reporting getters.

    Parameters
    ----------
    json : dict
        The parsed JSON, already through ``burnish.tools.validate`` (so no NaN or Infinity).
    file : str
        The asset as the caller named it; every message starts with it.
    folder : Path
        The folder relative URIs resolve against.
    glb_bin : bytes or None
        A GLB's BIN chunk, the data of ``buffers[0]`` when that has no ``uri``.
    budget : Budget or None
        The bytes this asset may still make the loader allocate (:mod:`burnish.scene.confine`);
        a fresh per-asset budget when None.
    """

    def __init__(self, json: dict, *, file: str, folder: Path, glb_bin: bytes | None = None,
                 budget: Budget | None = None):
        self.json, self.file, self.folder, self.glb_bin = json, file, folder, glb_bin
        self.budget = Budget() if budget is None else budget
        self._warnings: dict[str, None] = {}       # ordered, without repeats
        self._grouped: dict[str, list[str]] = {}   # message -> pointers where it applies
        self._arrays: dict[str, list] = {}

    # ------------------------------------------------------------------ messages

    def where(self, pointer: str) -> str:
        return f"{self.file}: {pointer}" if pointer else self.file

    def fail(self, pointer: str, message: str) -> NoReturn:
        error = SceneError(f"{self.where(pointer)}: {message}")
        error.pointer, error.detail = pointer, message   # for burnish validate's diagnostics
        raise error

    def charge(self, pointer: str, size: int, what: str) -> None:
        """Reserve ``size`` bytes of the asset's budget before allocating them; fails at ``pointer`` if they do not fit."""
        from .confine import BudgetError

        try:
            self.budget.charge(size, what)
        except BudgetError as error:
            self.fail(pointer, str(error))

    def warn(self, pointer: str, message: str) -> None:
        self._warnings[f"{self.where(pointer)}: {message}"] = None

    def warn_grouped(self, pointer: str, message: str) -> None:
        """A warning that may apply to many objects (an ignored attribute): reported once, with a count."""
        self._grouped.setdefault(message, []).append(pointer)

    def warnings(self) -> list[str]:
        """Every warning so far, grouped ones last as ``FILE: FIRST_POINTER: message (N places)``."""
        grouped = [f"{self.where(pointers[0])}: {message}"
                   + (f" (and {len(pointers) - 1} more like it)" if len(pointers) > 1 else "")
                   for message, pointers in self._grouped.items()]
        return [*self._warnings, *grouped]

    # ----------------------------------------------------------- structure

    def array(self, name: str) -> list:
        """A top-level array such as ``accessors``; ``[]`` when absent."""
        if name not in self._arrays:
            self._arrays[name] = self.list(self.json, name, "")
        return self._arrays[name]

    def element(self, name: str, index: int, pointer: str, noun: str) -> dict:
        """``json[name][index]`` as an object; ``pointer`` is where the index was read, for the message."""
        items = self.array(name)
        if not (_is_integer(index) and 0 <= index < len(items)):
            self.fail(pointer, index_message(index, items, noun))
        item = items[index]
        if not isinstance(item, dict):
            self.fail(f"/{name}/{index}", f"{preview(item)} is not an object")
        return item

    def obj(self, parent: dict, key: str, pointer: str, *, required: bool = False) -> dict | None:
        """``parent[key]`` as an object; None when absent and not required."""
        if key not in parent:
            if required:
                self.fail(pointer, f'missing required property "{key}"')
            return None
        value = parent[key]
        if not isinstance(value, dict):
            self.fail(pointer_join(pointer, key), f"{preview(value)} is not an object")
        return value

    def list(self, parent: dict, key: str, pointer: str, *, required: bool = False) -> list:
        """``parent[key]`` as an array; ``[]`` when absent and not required."""
        if key not in parent:
            if required:
                self.fail(pointer, f'missing required property "{key}"')
            return []
        value = parent[key]
        if not isinstance(value, list):
            self.fail(pointer_join(pointer, key), f"{preview(value)} is not an array")
        return value

    def extension(self, parent: dict, name: str, pointer: str) -> dict | None:
        """``parent.extensions[name]`` as an object, or None."""
        extensions = self.obj(parent, "extensions", pointer)
        if extensions is None:
            return None
        return self.obj(extensions, name, pointer_join(pointer, "extensions"))

    # -------------------------------------------------------------- values

    def index(self, parent: dict, key: str, pointer: str, name: str, noun: str, *,
              required: bool = False) -> int | None:
        """``parent[key]`` as a valid index into the top-level array ``name``; None when absent."""
        if key not in parent:
            if required:
                self.fail(pointer, f'missing required property "{key}"')
            return None
        self.element(name, parent[key], pointer_join(pointer, key), noun)
        return parent[key]

    def integer(self, parent: dict, key: str, pointer: str, default=MISSING, *,
                minimum: int | None = None, maximum: int | None = None) -> int:
        if self._absent(parent, key, pointer, default):
            return default
        value = parent[key]
        if not _is_integer(value):
            self.fail(pointer_join(pointer, key), f"{preview(value)} is not an integer")
        self._check_range(value, pointer_join(pointer, key), minimum, maximum)
        return value

    def number(self, parent: dict, key: str, pointer: str, default=MISSING, *,
               minimum: float | None = None, maximum: float | None = None,
               above: float | None = None, below: float | None = None) -> float:
        """A finite number in [minimum, maximum], > ``above`` and < ``below`` when given, as float."""
        if self._absent(parent, key, pointer, default):
            return default
        value = parent[key]
        where = pointer_join(pointer, key)
        if not _is_number(value) or not _is_finite(value):
            self.fail(where, f"{preview(value)} is not a number")
        self._check_range(value, where, minimum, maximum, above, below)
        return float(value)

    def numbers(self, parent: dict, key: str, pointer: str, length: int, default=MISSING, *,
                minimum: float | None = None, maximum: float | None = None) -> tuple[float, ...]:
        """An array of ``length`` finite numbers, each in [minimum, maximum], as a tuple of floats."""
        if self._absent(parent, key, pointer, default):
            return default
        value = parent[key]
        where = pointer_join(pointer, key)
        if not isinstance(value, list) or len(value) != length:
            self.fail(where, f"{preview(value)} is not an array of {length} numbers")
        for position, item in enumerate(value):
            if not _is_number(item) or not _is_finite(item):
                self.fail(pointer_join(where, position), f"{preview(item)} is not a number")
            self._check_range(item, pointer_join(where, position), minimum, maximum)
        return tuple(float(item) for item in value)

    def string(self, parent: dict, key: str, pointer: str, default=MISSING, *,
               allowed: tuple[str, ...] | None = None) -> str:
        if self._absent(parent, key, pointer, default):
            return default
        value = parent[key]
        where = pointer_join(pointer, key)
        if not isinstance(value, str):
            self.fail(where, f"{preview(value)} is not a string")
        if allowed is not None and value not in allowed:
            self.fail(where, f"{preview(value)} is not one of the allowed values "
                             f"(allowed: {', '.join(preview(a) for a in allowed)})")
        return value

    def boolean(self, parent: dict, key: str, pointer: str, default=MISSING) -> bool:
        if self._absent(parent, key, pointer, default):
            return default
        value = parent[key]
        if not isinstance(value, bool):
            self.fail(pointer_join(pointer, key), f"{preview(value)} is not a boolean")
        return value

    def enum(self, parent: dict, key: str, pointer: str, names: dict[int, str], default=MISSING) -> int:
        """An integer that must be a key of ``names`` (a GL enum such as a component type)."""
        if self._absent(parent, key, pointer, default):
            return default
        value = parent[key]
        if not _is_integer(value) or value not in names:
            allowed = ", ".join(f"{code} ({name})" for code, name in names.items())
            self.fail(pointer_join(pointer, key), f"{preview(value)} is not one of the allowed values "
                                                  f"(allowed: {allowed})")
        return value

    def name(self, parent: dict, pointer: str) -> str:
        """The object's ``name`` if it is a non-empty string, else its pointer (for messages)."""
        value = parent.get("name")
        return value if isinstance(value, str) and value else pointer

    # ------------------------------------------------------------- helpers

    def _absent(self, parent: dict, key: str, pointer: str, default) -> bool:
        """True when ``key`` is absent and has a default; fails when it is absent and required."""
        if key in parent:
            return False
        if default is MISSING:
            self.fail(pointer, f'missing required property "{key}"')
        return True

    def _check_range(self, value, where: str, minimum, maximum, above=None, below=None) -> None:
        if above is not None and not value > above:
            self.fail(where, f"{preview(value)} is not above {_bound(above)}")
        if below is not None and not value < below:
            self.fail(where, f"{preview(value)} is not below {_bound(below)}")
        if minimum is not None and value < minimum:
            allowed = f"{_bound(minimum)} … {_bound(maximum)}" if maximum is not None else f"≥ {_bound(minimum)}"
            self.fail(where, f"{preview(value)} is below {_bound(minimum)} (allowed: {allowed})")
        if maximum is not None and value > maximum:
            allowed = f"{_bound(minimum)} … {_bound(maximum)}" if minimum is not None else f"≤ {_bound(maximum)}"
            self.fail(where, f"{preview(value)} is above {_bound(maximum)} (allowed: {allowed})")
