"""Limits on the shape of JSON that burnish reads from assets, checked before parsing.

Python's ``json`` recurses once per nesting level, and so does everything that walks the
parsed value afterwards (``json.dumps`` in a message, schema validation): a file nested ~1000
deep ends in ``RecursionError`` somewhere. A glTF document needs about 8 levels (an extension
inside a texture transform inside a material); ``extras`` may add more, so the limit leaves
generous room while staying far below Python's recursion limit.
"""

from __future__ import annotations

import re

#: Deepest nesting of arrays and objects accepted (glTF itself needs ~8; Python recurses ~1000).
MAX_DEPTH = 128

_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


class TooDeep(ValueError):
    """JSON nested beyond MAX_DEPTH; the message gives the character offset."""


def check_depth(text: str) -> None:
    """Raise :class:`TooDeep` if arrays/objects in ``text`` nest more than MAX_DEPTH deep.

    A linear scan over brackets outside strings (strings are skipped whole by the regex);
    malformed JSON is left for the parser to report.
    """
    depth = 0
    for match in _TOKEN.finditer(text):
        token = match.group()
        if token in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                raise TooDeep(f"character {match.start()}: arrays and objects nest more than {MAX_DEPTH} deep "
                              f"(allowed: {MAX_DEPTH} levels)")
        elif token in "]}":
            depth -= 1
