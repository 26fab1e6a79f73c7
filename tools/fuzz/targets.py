"""The fuzzer's targets: the asset's world on disk, the readers run on one input, and the rule that classifies what they did.

Part of :mod:`burnish.tools.fuzz` (its docstring states the rule: only burnish's own clean
errors are expected; any other exception, a hang, a canary leak or a validate/loader
disagreement is a finding).
"""

from __future__ import annotations

import contextlib
import os
import random
import shutil
import signal
import tempfile
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from burnish.errors import CheckFailed, UsageError

from .mutators import CANARY_NAME, SAMPLES

TARGETS = ("gltf-load", "validate", "usd-load", "gltf-to-usd", "usd-to-gltf")
EXPECTED = (UsageError, CheckFailed)
# A sample loads in well under a second here; 20 s is far beyond any honest input.
DEFAULT_TIME_LIMIT_S = 20.0


# ================================================================== workspace


# Side of the reduced texture copies in the workspace. Decoding the samples' 512² 16-bit scratch
# maps took about 60 ms an input, most of the harness's time; 32² copies keep every format
# (bit depth, channels) and every code path of the readers at a fraction of the cost.
REDUCED_SIZE = 32


def reduced_textures(source: Path, target: Path) -> None:
    """Copy ``source``'s files to ``target``, PNGs cut down to at most :data:`REDUCED_SIZE` pixels a side."""
    from burnish.png import encode_png, read_png

    target.mkdir(parents=True, exist_ok=True)
    for path in sorted(source.iterdir()):
        if path.suffix.lower() == ".png":
            pixels = read_png(path)
            step = max(1, -(-max(pixels.shape[:2]) // REDUCED_SIZE))
            (target / path.name).write_bytes(encode_png(np.ascontiguousarray(pixels[::step, ::step])))
        elif path.is_file():
            shutil.copyfile(path, target / path.name)


class Workspace:
    """A temporary folder laid out like an asset's world (see the module docstring).

    ``asset/`` is the asset's folder: the sample textures, a symbolic link ``link.png`` to the
    canary and a FIFO ``pipe.png`` (opening it for reading would block); ``canary.txt`` lies
    just outside, with a random token that must never appear in a message or an output file.
    """

    def __init__(self, root: Path | None = None):
        self._temporary = None
        if root is None:
            self._temporary = tempfile.TemporaryDirectory(prefix="burnish-fuzz-")
            root = Path(self._temporary.name)
        self.root = root
        self.asset = root / "asset"
        self.out = root / "out"
        self.asset.mkdir(parents=True, exist_ok=True)
        self.out.mkdir(exist_ok=True)
        self.token = f"BURNISH-CANARY-{random.SystemRandom().getrandbits(64):016x}"
        (root / CANARY_NAME).write_text(self.token * 4 + "\n")
        if not (self.asset / "textures").exists():
            reduced_textures(SAMPLES / "textures", self.asset / "textures")
        link = self.asset / "link.png"
        if not link.is_symlink():
            link.symlink_to(Path("..") / CANARY_NAME)
        pipe = self.asset / "pipe.png"
        if hasattr(os, "mkfifo") and not pipe.exists():
            os.mkfifo(pipe)
        self._written: list[Path] = []

    def write(self, files: dict[str, bytes]) -> None:
        self.clear()
        for name, data in files.items():
            path = self.asset / name
            if path.parent != self.asset:   # a seed's .bin in a subfolder
                path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
            self._written.append(path)

    def clear(self) -> None:
        for path in self._written:
            path.unlink(missing_ok=True)
        self._written = []
        if any(self.out.iterdir()):
            shutil.rmtree(self.out, ignore_errors=True)
            self.out.mkdir()

    def leaked(self, text: str) -> bool:
        """True if ``text`` or any output file holds the canary's token."""
        if self.token in text:
            return True
        for path in self.out.rglob("*"):
            if path.is_file() and self.token.encode() in path.read_bytes():
                return True
        return False

    def close(self) -> None:
        if self._temporary is not None:
            self._temporary.cleanup()


# ==================================================================== targets


def _case(workspace: Workspace, files: dict[str, bytes]) -> Path:
    name = next(name for name in files if name.startswith("case."))
    return workspace.asset / name


def run_target(target: str, workspace: Workspace, files: dict[str, bytes]) -> None:
    """Run one target on one input already written to ``workspace``; raises what the code raised."""
    case = _case(workspace, files)
    if target == "gltf-load":
        from burnish.scene.gltf import load

        load(case)
    elif target == "usd-load":
        from burnish.scene.usd import load

        load(case)
    elif target == "validate":
        from burnish.scene.gltf import load
        from burnish.tools.validate.check import validate_path
        from burnish.tools.validate.report import has_errors

        if has_errors(validate_path(case)):
            raise CheckFailed("burnish validate reports errors")
        try:
            load(case)
        except UsageError as error:
            raise Disagreement(f"burnish validate reports 0 errors but the loader refuses: {error}") from None
    elif target == "gltf-to-usd":
        from burnish.tools.usd.convert import convert

        convert(case, workspace.out / "converted.usda")
    elif target == "usd-to-gltf":
        from burnish.tools.usd.convert import convert

        convert(case, workspace.out / "converted.gltf")
    else:
        raise ValueError(f"unknown fuzz target {target!r} (allowed: {', '.join(TARGETS)})")


def kinds_for(target: str) -> tuple[str, ...]:
    return ("usda",) if target in ("usd-load", "usd-to-gltf") else ("gltf", "glb")


class Disagreement(Exception):
    """``burnish validate`` passed a file that the loader refuses (a finding, not an expected error)."""


class Timeout(BaseException):
    """The input ran past the time limit (a BaseException, so that no ``except Exception`` swallows it)."""


@contextlib.contextmanager
def time_limit(seconds: float):
    """Raise :class:`Timeout` after ``seconds`` of the process's CPU time (ITIMER_PROF).

    CPU time, not wall time, so that a long run at nice 19 on a busy machine does not count
    the time other processes took as a hang; a blocked read (a FIFO) is caught by the
    wall-clock guard at 10 × the limit.
    """
    if seconds <= 0 or not hasattr(signal, "setitimer"):
        yield
        return

    def expire(signum, frame):
        raise Timeout(f"took longer than {seconds:g} s of CPU time" if signum == signal.SIGPROF
                      else f"blocked for {10 * seconds:g} s")

    previous = signal.signal(signal.SIGPROF, expire), signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    signal.setitimer(signal.ITIMER_REAL, 10 * seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGPROF, previous[0])
        signal.signal(signal.SIGALRM, previous[1])


@dataclass
class Outcome:
    """What one input did: ``ok``, ``expected`` (a clean burnish error) or ``finding``."""

    status: str
    kind: str = ""
    message: str = ""
    trace: str = ""


def check_one(target: str, workspace: Workspace, files: dict[str, bytes],
              time_limit_s: float = DEFAULT_TIME_LIMIT_S) -> Outcome:
    """Write ``files``, run ``target`` on them and classify the result by the module docstring's rule."""
    workspace.write(files)
    try:
        with time_limit(time_limit_s):
            run_target(target, workspace, files)
        outcome = Outcome("ok")
    except EXPECTED as error:
        outcome = Outcome("expected", type(error).__name__, str(error))
    except (Exception, Timeout, RecursionError, MemoryError) as error:   # noqa: B902 - every other error is a finding
        outcome = Outcome("finding", type(error).__name__, str(error)[:2000], traceback.format_exc(limit=-8))
    if outcome.status != "finding" and workspace.leaked(outcome.message):
        outcome = Outcome("finding", "CanaryLeak", "the canary file outside the asset's folder was read: its token "
                                                   "appears in the message or an output file")
    return outcome
