"""Writers that finish or leave nothing behind.

Every command that writes files (convert and its ``textures/`` folder, render, reference render,
samples, scratches) either completes or removes what it made:

- :func:`replace_from_temporary`: write a file under a temporary name in the target's folder,
  then rename it onto the target (a reader never sees half a file; a failure leaves no file);
- :func:`write_atomic`: the same for bytes (or a stream) already in hand, flushed to disk;
- :class:`NewFiles`: remember every file and folder a multi-file writer creates, and remove
  them again if the writer fails (files it did not create are never touched);
- :func:`output_folder`: create the folder an output goes into (commands accept ``-o
  new/folder/x.png``), remembered by a :class:`NewFiles` so a failure removes it again.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


@contextlib.contextmanager
def replace_from_temporary(target: str | os.PathLike, *, suffix: str | None = None):
    """Yield a temporary path beside ``target``; on success rename it onto ``target``, else delete it.

    suffix : the temporary file's suffix (default ``target``'s, for writers that pick the
    format from the name, such as USD's ``Export`` and OpenImageIO).
    """
    target = Path(target)
    handle, name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=f".partial{suffix or target.suffix}",
                                    dir=target.parent)
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)


def write_atomic(path: str | os.PathLike, data: bytes | None = None, *, writer=None) -> None:
    """Write a file atomically: a temporary file in the same folder, then ``os.replace``.

    A reader never sees a half-written file, and a failure leaves any previous file intact.

    Parameters
    ----------
    path : path of the file to create or replace.
    data : the bytes to write; or
    writer : a callable ``writer(file)`` that streams the content into a binary file object.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        give_default_mode(tmp)
        with os.fdopen(fd, "wb") as file:
            if writer is not None:
                writer(file)
            else:
                file.write(data)
            file.flush()
            os.fsync(file.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def give_default_mode(path: str | os.PathLike) -> None:
    """mkstemp makes a file private (0600); give it the mode a plain ``open()`` would (0666 − umask)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


class NewFiles:
    """The files and folders one writer creates; :meth:`discard` removes them (newest first).

    Use as a context manager: leaving the block with an exception discards everything recorded.
    """

    def __init__(self) -> None:
        self.files: list[Path] = []
        self.folders: list[Path] = []

    def folder(self, path: str | os.PathLike) -> Path:
        """``mkdir -p path``, recording each folder that did not exist."""
        path = Path(path)
        missing = [p for p in (path, *path.parents) if not p.exists()]
        for folder in reversed(missing):
            folder.mkdir()
            self.folders.append(folder)
        return path

    def file(self, path: str | os.PathLike) -> Path:
        """Record ``path`` as created by this writer (call before writing it); creates its folder."""
        path = Path(path)
        self.folder(path.parent)
        if not path.exists():
            self.files.append(path)
        return path

    def discard(self) -> None:
        for path in reversed(self.files):
            path.unlink(missing_ok=True)
        for folder in reversed(self.folders):
            with contextlib.suppress(OSError):   # not empty: something else wrote there too
                folder.rmdir()
        self.files, self.folders = [], []

    def __enter__(self) -> "NewFiles":
        return self

    def __exit__(self, kind, value, traceback) -> None:
        if kind is not None:
            self.discard()


def output_folder(path: str | os.PathLike, created: NewFiles | None = None) -> Path:
    """Create the folder that the output file ``path`` goes into; returns ``path``."""
    path = Path(path)
    if created is not None:
        created.folder(path.parent)
    else:
        path.parent.mkdir(parents=True, exist_ok=True)
    return path
