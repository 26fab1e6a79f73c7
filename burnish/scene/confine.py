"""One rule for every file an asset names, glTF and USD alike, and the asset's memory budget.

An asset is untrusted input. Whatever names a file (a glTF buffer or image ``uri``, a USD
sublayer, reference, payload, value clip or texture ``asset`` path), the file is read only if

1. it resolves, symbolic links followed, inside the asset's own folder or inside a folder the
   user allowed (``burnish --allow-dir DIR COMMAND …``, or :func:`allowed_folders`). One
   exception, for files that ship with burnish and so are not untrusted input: the USD twins
   in the repository's ``samples/usd/`` may read the scratch maps of ``samples/textures/``;
2. it is a regular file (not a folder, device, FIFO or socket: ``/dev/zero`` and
   ``/proc/self/environ`` are refused by rule 1 already, a FIFO inside the folder by this one);
3. it is read with a size limit known before the first byte is read (:func:`read_file`).

A refusal names the path as the asset wrote it and the rule; it never quotes the file's bytes.

The budget (:class:`Budget`) bounds what one asset may make the loader allocate: buffers,
decoded accessors (zero-filled ones included), images and USD layers, in total. Every charge
is made *before* the allocation it pays for, so a 5 KB file cannot ask for terabytes. The
figure, :data:`MAX_DECODED_BYTES`, is stated in the spec's implementation notes
(spec/EXT_materials_scratched_anisotropy/README.md, §4.9).
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import stat
from pathlib import Path

# 1 GiB of decoded data per asset: one 16384² RGBA8 image (the largest image size the loader
# accepts, burnish.scene.images.MAX_IMAGE_SIZE), or about 22 million vertices with position,
# normal, tangent and one uv set (48 bytes each). The largest sample uses 2.7 MB.
MAX_DECODED_BYTES = 1 << 30
GIB = float(1 << 30)

_extra_folders: contextvars.ContextVar[tuple[Path, ...]] = contextvars.ContextVar("burnish_allowed", default=())


class ConfinementError(ValueError):
    """A file an asset names that is refused: outside the allowed folders, not a regular file, too large."""


class BudgetError(ValueError):
    """An asset that would make the loader allocate more than its budget."""


@contextlib.contextmanager
def allowed_folders(folders):
    """Allow files under ``folders`` (besides each asset's own folder) inside the ``with`` block."""
    resolved = tuple(Path(folder).resolve() for folder in folders)
    token = _extra_folders.set(_extra_folders.get() + resolved)
    try:
        yield resolved
    finally:
        _extra_folders.reset(token)


# burnish's own samples (rule 1's exception); absent in an installation without the repository.
SAMPLES = Path(__file__).resolve().parents[2] / "samples"
SHIPPED = {SAMPLES / "usd": SAMPLES / "textures"}     # asset folder → the one more folder it may read


def roots(asset_folder: Path) -> tuple[Path, ...]:
    """The folders files may lie in: the asset's folder, then the ones the user allowed."""
    folder = Path(asset_folder).resolve()
    shipped = (SHIPPED[folder],) if folder in SHIPPED else ()
    return (folder, *shipped, *_extra_folders.get())


def allowed_text(asset_folder: Path) -> str:
    extra = _extra_folders.get()
    if not extra:
        return "allowed: files inside the asset's folder, or a folder named with `burnish --allow-dir DIR`"
    return f"allowed: files inside the asset's folder or {', '.join(str(folder) for folder in extra)}"


def check_file(path: str | os.PathLike, asset_folder: Path, *, name: str) -> Path:
    """The resolved path of ``path`` if rules 1 and 2 allow it; ``name`` is how the asset wrote it.

    Raises
    ------
    ConfinementError
        Outside every allowed folder (after symbolic links), missing, or not a regular file.
    """
    try:
        resolved = Path(path).resolve(strict=False)
    except (OSError, RuntimeError):  # a symbolic-link loop
        raise ConfinementError(f"{name}: the path cannot be resolved (a symbolic-link loop?)") from None
    allowed = roots(asset_folder)
    if not any(resolved.is_relative_to(root) for root in allowed):
        lexical = Path(os.path.abspath(path))      # where the path points before links are followed
        inside = (Path(os.path.abspath(asset_folder)), *allowed)
        through = " through a symbolic link" if any(lexical.is_relative_to(root) for root in inside) else ""
        raise ConfinementError(f"{name} resolves outside the asset's folder{through}, which is refused "
                               f"({allowed_text(asset_folder)})")
    try:
        mode = os.stat(resolved).st_mode
    except FileNotFoundError:
        raise ConfinementError(f"{name}: file not found") from None
    except OSError as error:
        raise ConfinementError(f"{name}: cannot read: {error.strerror or error}") from None
    if stat.S_ISDIR(mode):
        raise ConfinementError(f"{name} names a folder, not a file")
    if not stat.S_ISREG(mode):
        raise ConfinementError(f"{name} is not a regular file (a device, FIFO or socket), which is refused")
    return resolved


def file_size(path: Path) -> int:
    return os.stat(path).st_size


def read_file(path: Path, limit: int, *, name: str, exact: int | None = None) -> bytes:
    """The bytes of a file that :func:`check_file` allowed, at most ``limit`` of them.

    ``exact``: read only the first ``exact`` bytes (a glTF buffer's ``byteLength``); the file
    must hold at least that many. Otherwise a file larger than ``limit`` is refused unread.
    The file is opened without following a final symbolic link and without blocking, and its
    type is checked again on the open descriptor, so a file swapped after the check is caught.

    Raises
    ------
    ConfinementError
        Not a regular file once opened, larger than ``limit``, shorter than ``exact``, unreadable.
    """
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        descriptor = os.open(path, flags)
    except OSError as error:
        raise ConfinementError(f"{name}: cannot open: {error.strerror or error}") from None
    with os.fdopen(descriptor, "rb", buffering=0) as stream:
        info = os.fstat(descriptor)
        if not stat.S_ISREG(info.st_mode):
            raise ConfinementError(f"{name} is not a regular file, which is refused")
        wanted = info.st_size if exact is None else exact
        if exact is not None and info.st_size < exact:
            raise ConfinementError(f"{name}: {exact} bytes declared but the file holds {info.st_size} (truncated)")
        if wanted > limit:
            raise ConfinementError(f"{name} is {wanted} bytes, more than this loader reads "
                                   f"(allowed: ≤ {limit} bytes, the asset's remaining budget)")
        try:
            data = _read_exactly(stream, wanted)
        except OSError as error:
            raise ConfinementError(f"{name}: cannot read: {error.strerror or error}") from None
    if len(data) < wanted:
        raise ConfinementError(f"{name}: the file shrank while it was read ({len(data)} of {wanted} bytes)")
    return data


def _read_exactly(stream, size: int) -> bytes:
    chunks, left = [], size
    while left > 0:
        chunk = stream.read(min(left, 1 << 24))
        if not chunk:
            break
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


class Budget:
    """The bytes one asset may still make the loader allocate (see the module docstring).

    Parameters
    ----------
    limit : total bytes; default :data:`MAX_DECODED_BYTES`.
    """

    def __init__(self, limit: int = MAX_DECODED_BYTES):
        self.limit, self.used = limit, 0

    @property
    def left(self) -> int:
        return max(self.limit - self.used, 0)

    def charge(self, size: int, what: str) -> None:
        """Reserve ``size`` bytes for ``what``; :class:`BudgetError` (nothing reserved) if they do not fit."""
        if size < 0 or self.used + size > self.limit:
            raise BudgetError(f"{what} needs {size} bytes, and with the {self.used} already decoded that exceeds "
                              f"the per-asset budget of {self.limit} bytes ({self.limit / GIB:g} GiB, spec §4.9)")
        self.used += size
