"""JSON values as the checks see them: parsing that keeps NaN and Infinity findable, JSON pointers, and values quoted in messages.

Imports the standard library and burnish.tools.json_limits only, so that the scene loader can use it too.
"""

from __future__ import annotations

import json
import math
import sys

from burnish.tools.json_limits import check_depth


VALUE_PREVIEW_CHARS = 60       # longest JSON value quoted inside a message


class NonFinite(float):
    """A NaN or ±Infinity read from JSON, remembering how the file spelled it.

    Python's ``json`` accepts ``NaN``, ``Infinity`` and ``-Infinity`` (which
    JSON does not) and turns literals such as ``1e999`` into ``inf``; the
    parser hooks below return this subclass instead so the value can be found
    and reported by its JSON pointer.
    """

    text: str

    def __new__(cls, text: str) -> "NonFinite":
        value = super().__new__(cls, float(text))
        value.text = text
        return value


def _parse_float(text: str) -> float:
    value = float(text)
    return value if math.isfinite(value) else NonFinite(text)


def _parse_int(text: str) -> int:
    """An integer literal; one beyond float64's range (a 400-digit literal) becomes a NonFinite."""
    value = int(text)
    return value if abs(value) <= MAX_FLOAT_INTEGER else NonFinite(text)


MAX_FLOAT_INTEGER = int(sys.float_info.max)


def loads(text: str):
    """Parse JSON text, turning NaN, ±Infinity and overflowing literals into :class:`NonFinite`.

    Nesting beyond ``json_limits.MAX_DEPTH`` raises ``json_limits.TooDeep`` (a ``ValueError``)
    before parsing. Raises ``json.JSONDecodeError`` or ``ValueError`` like ``json.loads``.
    """
    check_depth(text)
    return json.loads(text, parse_constant=NonFinite, parse_float=_parse_float, parse_int=_parse_int)


def pointer_join(pointer: str, *tokens) -> str:
    """Append reference tokens to a JSON pointer, escaping ``~`` and ``/`` (RFC 6901 §3)."""
    for token in tokens:
        pointer += "/" + str(token).replace("~", "~0").replace("/", "~1")
    return pointer


def find_non_finite(document, pointer: str = "") -> list[tuple[str, NonFinite]]:
    """Every :class:`NonFinite` in a parsed JSON tree, as ``(pointer, value)`` in document order."""
    found = []
    stack = [(pointer, document)]
    while stack:
        where, value = stack.pop()
        if isinstance(value, NonFinite):
            found.append((where, value))
        elif isinstance(value, dict):
            stack.extend((pointer_join(where, key), item) for key, item in reversed(value.items()))
        elif isinstance(value, list):
            stack.extend((pointer_join(where, index), item)
                         for index, item in reversed(list(enumerate(value))))
    return found


def non_finite_message(value: NonFinite) -> str:
    if value.text in ("NaN", "Infinity", "-Infinity"):
        return f"{value.text} is not a finite number (allowed: finite numbers; JSON has no NaN or Infinity)"
    text = value.text if len(value.text) <= 40 else f"{value.text[:20]}… ({len(value.text)} characters)"
    return f"{text} overflows to {'-' if value < 0 else ''}Infinity (allowed: finite numbers)"


def preview(value) -> str:
    """A value as it would appear in JSON, shortened for a message."""
    if isinstance(value, NonFinite):
        return value.text if len(value.text) <= VALUE_PREVIEW_CHARS else value.text[:VALUE_PREVIEW_CHARS - 1] + "…"
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    if isinstance(value, (int, float)):
        return number(value)
    text = json.dumps(value, ensure_ascii=False, default=str)
    if len(text) > VALUE_PREVIEW_CHARS:
        text = text[:VALUE_PREVIEW_CHARS - 1] + "…"
    return text


def number(value) -> str:
    """``0.0`` → ``0``, ``100000.0`` → ``100000``; other numbers as Python writes them."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e16:
        return str(int(value))
    return repr(value)


def json_type(value) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if value is None:
        return "null"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    return "an object"


def index_message(value, array: list, noun: str) -> str:
    """``5 is not a texture index (the asset has 2 textures; allowed: 0 … 1)``."""
    if not array:
        return f"{preview(value)} is not a {noun} index (the asset has no {noun}s)"
    count = f"{len(array)} {noun}{'' if len(array) == 1 else 's'}"
    return f"{preview(value)} is not a{'n' if noun[0] in 'aeiou' else ''} {noun} index " \
           f"(the asset has {count}; allowed: 0 … {len(array) - 1})"
