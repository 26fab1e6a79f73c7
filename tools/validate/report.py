"""What ``burnish validate`` reports: a :class:`Diagnostic` per problem, its severity, and the names of the extensions checked.

Every check (schema, rules, reading, traps, the loaders' checks, USD stages) returns lists of these.
"""

from __future__ import annotations

from dataclasses import dataclass


EXTENSION = "EXT_materials_scratched_anisotropy"
KHR_TEXTURE_TRANSFORM = "KHR_texture_transform"
KHR_MATERIALS_ANISOTROPY = "KHR_materials_anisotropy"
ERROR = "error"
WARNING = "warning"


@dataclass(frozen=True)
class Diagnostic:
    """One problem found in one file.

    Attributes
    ----------
    severity : str
        ``"error"`` or ``"warning"``.
    file : str
        The file as it was named on the command line.
    pointer : str
        RFC 6901 JSON pointer into the file's JSON (the GLB's JSON chunk);
        ``""`` for the whole file, e.g. a GLB container error whose message
        names the byte offset instead.
    message : str
        What is wrong, with the allowed values where there are any.
    """

    severity: str
    file: str
    pointer: str
    message: str

    def format(self, *, with_file: bool = True) -> str:
        """The text form: ``FILE: POINTER: [warning: ]MESSAGE``."""
        parts = [self.file] if with_file else []
        if self.pointer:
            parts.append(self.pointer)
        parts.append(f"warning: {self.message}" if self.severity == WARNING else self.message)
        return ": ".join(parts)

    def as_dict(self) -> dict:
        """The ``--json`` form: ``{severity, file, pointer, message}``."""
        return {"severity": self.severity, "file": self.file, "pointer": self.pointer,
                "message": self.message}


def unique(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    """Drop repeats (two materials sharing one broken texture), keeping the first."""
    return list(dict.fromkeys(diagnostics))


def has_errors(diagnostics: list[Diagnostic]) -> bool:
    return any(d.severity == ERROR for d in diagnostics)
