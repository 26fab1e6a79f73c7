"""Structure-aware fuzzing of burnish's readers: the glTF loader, the validator, the USD reader, both converters.

Every input is a sample (``samples/*.gltf|.glb``, ``samples/invalid/*.gltf``, the USD twins
as ``.usda`` text) changed by a few seeded mutations that know the format:

- **JSON** (``.gltf`` and a GLB's JSON chunk): a value replaced by one from :data:`INTERESTING`
  (0, −1, huge and tiny numbers, a 400-digit integer, wrong types, deep nesting), a key
  deleted, an array element duplicated, an index pushed past its array, a number scaled, a
  ``uri`` pointed at a hostile path (:func:`hostile_paths`), a subtree copied elsewhere;
- **binary** (``.bin`` buffers, whole ``.glb`` files): bits flipped, 32-bit words set to edge
  values, truncation, GLB chunk lengths changed;
- **USD text** (``.usda``): numbers replaced, ``@asset@`` paths pointed at hostile paths,
  lines deleted or repeated, tokens swapped, the file truncated.

An input ``i`` of target ``T`` with seed ``S`` is a pure function of ``(S, T, i)``, so a
finding can be regenerated from its record.

The rule for exceptions: only burnish's own clean errors (:class:`burnish.errors.UsageError`
and its subclasses such as ``SceneError``, and :class:`burnish.errors.CheckFailed`) are
*expected*. Anything else (``KeyError``, ``RecursionError``, ``Tf.ErrorException``,
``MemoryError``, …) is a finding, and so are: an input that takes longer than the time limit
(a hang), an error message or output file holding the bytes of the canary file that sits
just outside the asset's folder (a read outside the folder), and for the ``validate``
target, a file that ``burnish validate`` passes with 0 errors but the loader refuses.

Findings are written as folders (the input files and ``finding.json``); copied into
``tools/tests/fuzz_regressions/`` they are replayed by ``tools/tests/test_fuzz.py``.
"""

from __future__ import annotations

import contextlib
import copy
import json
import os
import random
import re
import shutil
import signal
import struct
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from burnish.errors import CheckFailed, UsageError

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"
REGRESSIONS = ROOT / "tools" / "tests" / "fuzz_regressions"
TARGETS = ("gltf-load", "validate", "usd-load", "gltf-to-usd", "usd-to-gltf")
EXPECTED = (UsageError, CheckFailed)
# A sample loads in well under a second here; 20 s is far beyond any honest input.
DEFAULT_TIME_LIMIT_S = 20.0
CANARY_NAME = "canary.txt"
PROGRESS_EVERY = 250        # inputs between tally lines of a long run

INTERESTING = [0, -1, 1, 2, 3, 255, 256, 65535, 65536, 2 ** 31 - 1, 2 ** 31, 2 ** 32, 2 ** 53 + 1, 2 ** 64,
               -2 ** 63, 10 ** 400, 0.5, -0.0, 1e-300, 1e-45, 1e38, 3.5e38, 1e308, -1e308, 6.283185307179586e39,
               "", "x", "VEC3", "SCALAR", "MAT4", "image/png", None, True, False, [], {}, [0], [None],
               {"": {}}, [[[[[[[[[[[[[[[[0]]]]]]]]]]]]]]]], "\u0000", "é" * 3]
# 32-bit words a reader might treat specially (lengths, counts, magic numbers).
WORDS = [0, 1, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF, 0x46546C67, 0x4E4F534A, 0x004E4942, 12, 20]
USD_NUMBERS = ["0", "-1", "1e308", "-1e308", "1e-300", "nan", "inf", "-inf", "18446744073709551616", "1e39",
               "3", "65536", "0.0"]
USD_TOKENS = ["Mesh", "Xform", "Scope", "Material", "Shader", "Camera", "DistantLight", "SphereLight",
              "float", "int", "token", "asset", "double3", "float3[]", "int[]", "rel", "over", "class", "def"]


# How many changes an input gets: mostly one or two, so that most inputs get past the parser.
CHANGES = (1, 1, 1, 1, 2, 2, 3, 4)


def hostile_paths(root: Path) -> list[str]:
    """Paths an asset might name to read outside its folder, or to hang or exhaust the reader."""
    return ["../" + CANARY_NAME, "%2e%2e/" + CANARY_NAME, str(root / CANARY_NAME), "/etc/passwd",
            "/proc/self/environ", "/dev/zero", "file:///etc/passwd", "textures", "link.png", "pipe.png",
            "textures/../../" + CANARY_NAME, "missing.png", "http://example.invalid/x.png", ""]


# =================================================================== mutations


def _places(tree, limit: int = 4000) -> list[tuple[object, object]]:
    """(container, key) for every value in a JSON tree (breadth first, at most ``limit``)."""
    places, queue = [], [tree]
    while queue and len(places) < limit:
        node = queue.pop(0)
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
        for key, value in items:
            places.append((node, key))
            if isinstance(value, (dict, list)):
                queue.append(value)
    return places


def _nudge(value, rng: random.Random):
    """A value of the same JSON type, a little or a lot off (a gentle change that keeps the schema's types)."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return max(value + rng.choice([-1, 1, 2, -2, 7, 1000]), 0) if rng.random() < 0.8 else value * 2 ** 20
    if isinstance(value, float):
        return value * rng.choice([-1.0, 0.0, 0.5, 2.0, 1e3, 1e-3, 1e30, 1e-30]) + rng.choice([0.0, 1e-7, -1e-7])
    if isinstance(value, str):
        return rng.choice([value + "x", value.upper(), "", value * 2, "é"])
    if isinstance(value, list) and value:
        return value[:-1] if rng.random() < 0.5 else value + [copy.deepcopy(value[-1])]
    return value


def mutate_json(document, rng: random.Random, workspace):
    """A copy of a JSON tree with a few structure-aware changes (see the module docstring).

    Half the inputs get *gentle* changes only (:func:`_nudge`: same type, other value), so that
    they pass the schema and reach the loaders' deeper checks and the converters.
    """
    document = copy.deepcopy(document)
    gentle = rng.random() < 0.5
    for _ in range(rng.choice(CHANGES)):
        places = _places(document)
        if not places:
            return rng.choice(INTERESTING)
        container, key = rng.choice(places)
        value = container[key]
        if gentle:
            container[key] = _nudge(value, rng)
            continue
        op = rng.randrange(9)
        if op == 0:
            container[key] = copy.deepcopy(rng.choice(INTERESTING))
        elif op == 1:
            del container[key]
        elif op == 2 and isinstance(value, list) and value:
            value.append(copy.deepcopy(rng.choice(value)))
        elif op == 3 and isinstance(value, int) and not isinstance(value, bool):
            container[key] = value + rng.choice([1, -1, 2, 100, 2 ** 31, -value - 1])
        elif op == 4 and isinstance(value, (int, float)) and not isinstance(value, bool):
            container[key] = value * rng.choice([-1, 0, 2, 1e10, 1e-10, 1e300])
        elif op == 5 and (key == "uri" or isinstance(value, str)):
            container[key] = rng.choice(hostile_paths(workspace.root))
        elif op == 6:
            other_container, other_key = rng.choice(places)
            container[key] = copy.deepcopy(other_container[other_key])
        elif op == 7 and isinstance(value, dict):
            value[rng.choice(["extensions", "extras", "uri", "bufferView", "sparse", "children", "mesh",
                              "camera", "matrix", "scale", "rotation", "byteStride", "normalized"])] = \
                copy.deepcopy(rng.choice(INTERESTING))
        else:
            container[key] = copy.deepcopy(rng.choice(INTERESTING))
    return document


def mutate_bytes(data: bytes, rng: random.Random) -> bytes:
    """1 to 4 byte-level changes: flipped bits, edge-value words, truncation, spans deleted or repeated."""
    data = bytearray(data)
    for _ in range(rng.choice(CHANGES)):
        op = rng.randrange(6)
        if not data:
            data += bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
            continue
        at = rng.randrange(len(data))
        if op == 0:
            data[at] ^= 1 << rng.randrange(8)
        elif op == 1:
            data[at:at + 4] = struct.pack("<I", rng.choice(WORDS))
        elif op == 2:
            del data[at:]
        elif op == 3:
            del data[at:at + rng.randint(1, 64)]
        elif op == 4:
            data[at:at] = data[at:at + rng.randint(1, 64)]
        else:
            data[at] = rng.randrange(256)
    return bytes(data)


def _glb(document: dict, binary: bytes | None) -> bytes:
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    if binary is not None:
        binary += b"\0" * (-len(binary) % 4)
        body += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def _glb_parts(data: bytes) -> tuple[dict, bytes | None]:
    json_length = struct.unpack_from("<I", data, 12)[0]
    document = json.loads(data[20:20 + json_length])
    rest = 20 + json_length
    binary = data[rest + 8:rest + 8 + struct.unpack_from("<I", data, rest)[0]] if len(data) > rest + 8 else None
    return document, binary


def mutate_usda(text: str, rng: random.Random, workspace) -> str:
    """1 to 4 changes to USD text: numbers, asset paths, lines, tokens, truncation."""
    lines = text.splitlines()
    for _ in range(rng.choice(CHANGES)):
        if not lines:
            break
        op = rng.randrange(7)
        at = rng.randrange(len(lines))
        line = lines[at]
        if op == 0 and re.search(r"-?\d+(\.\d+)?(e[-+]?\d+)?", line):
            matches = list(re.finditer(r"-?\d+(\.\d+)?(e[-+]?\d+)?", line))
            match = rng.choice(matches)
            lines[at] = line[:match.start()] + rng.choice(USD_NUMBERS) + line[match.end():]
        elif op == 1:
            assets = [i for i, candidate in enumerate(lines) if "@" in candidate]
            if assets:
                at = rng.choice(assets)
                lines[at] = re.sub(r"@[^@]*@", lambda _: f"@{rng.choice(hostile_paths(workspace.root))}@", lines[at], count=1)
        elif op == 2:
            del lines[at]
        elif op == 3:
            lines.insert(at, line)
        elif op == 4:
            words = line.split()
            if words:
                words[rng.randrange(len(words))] = rng.choice(USD_TOKENS)
                lines[at] = " ".join(words)
        elif op == 5:
            lines = lines[:at]
        else:
            lines.insert(at, rng.choice([
                f'    asset inputs:file = @{rng.choice(hostile_paths(workspace.root))}@',
                f'    prepend references = @{rng.choice(hostile_paths(workspace.root))}@',
                f'    payload = @{rng.choice(hostile_paths(workspace.root))}@',
                f'    subLayers = [@{rng.choice(hostile_paths(workspace.root))}@]',
                '    custom string gltf:json = "{not json"',
                '    customData = { string "gltf:json" = "[1, 2" }']))
    return "\n".join(lines) + "\n"


# ===================================================================== seeds


@dataclass
class Seed:
    """One sample as the fuzzer starts from it: its kind and its files (name → bytes)."""

    name: str
    kind: str                       # "gltf", "glb" or "usda"
    files: dict[str, bytes] = field(default_factory=dict)


def load_seeds() -> list[Seed]:
    """The samples: every ``.gltf`` with its ``.bin`` files, the ``.glb`` files, the USD twins as text."""
    seeds = []
    for path in sorted([*SAMPLES.glob("*.gltf"), *(SAMPLES / "invalid").glob("*.gltf")]):
        files = {"case.gltf": path.read_bytes()}
        for uri in re.findall(r'"uri"\s*:\s*"([^"]+\.bin)"', path.read_text()):
            if (path.parent / uri).is_file():
                files[uri] = (path.parent / uri).read_bytes()
        seeds.append(Seed(path.stem, "gltf", files))
    for path in sorted(SAMPLES.glob("*.glb")):
        seeds.append(Seed(path.stem, "glb", {"case.glb": path.read_bytes()}))
    seeds += usd_seeds()
    return seeds


def usd_seeds() -> list[Seed]:
    from pxr import Sdf

    seeds = []
    for path in sorted((SAMPLES / "usd").glob("*.usd*")):
        text = Sdf.Layer.FindOrOpen(str(path)).ExportToString()
        seeds.append(Seed(path.stem, "usda", {"case.usda": text.replace("@../textures/", "@./textures/").encode()}))
    return seeds


def mutate(seed: Seed, rng: random.Random, workspace) -> dict[str, bytes]:
    """The files of one fuzz input made from ``seed``."""
    files = dict(seed.files)
    if seed.kind == "gltf":
        if rng.random() < 0.9:
            try:
                document = json.loads(files["case.gltf"])
            except ValueError:
                document = {}
            files["case.gltf"] = json.dumps(mutate_json(document, rng, workspace)).encode()
        else:
            files["case.gltf"] = mutate_bytes(files["case.gltf"], rng)
        bins = [name for name in files if name.endswith(".bin")]
        if bins and rng.random() < 0.3:
            name = rng.choice(bins)
            files[name] = mutate_bytes(files[name], rng)
    elif seed.kind == "glb":
        if rng.random() < 0.6:
            document, binary = _glb_parts(files["case.glb"])
            if rng.random() < 0.7:
                document = mutate_json(document, rng, workspace)
            elif binary is not None:
                binary = mutate_bytes(binary, rng)
            files["case.glb"] = _glb(document, binary)
        else:
            files["case.glb"] = mutate_bytes(files["case.glb"], rng)
    else:
        files["case.usda"] = mutate_usda(files["case.usda"].decode("utf-8", "replace"), rng, workspace).encode()
    return files


# ================================================================== workspace


# Side of the reduced texture copies in the workspace. Decoding the samples' 512² 16-bit scratch
# maps took about 60 ms an input, most of the harness's time; 32² copies keep every format
# (bit depth, channels) and every code path of the readers at a fraction of the cost.
REDUCED_SIZE = 32


def reduced_textures(source: Path, target: Path) -> None:
    """Copy ``source``'s files to ``target``, PNGs cut down to at most :data:`REDUCED_SIZE` pixels a side."""
    from .png import encode_png, read_png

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


def input_for(seeds: list[Seed], target: str, seed: int, index: int, workspace: Workspace) -> tuple[Seed, dict]:
    """Input ``index`` of ``target`` under ``seed``: a pure function of the three (module docstring)."""
    rng = random.Random(f"{seed}:{target}:{index}")
    pool = [s for s in seeds if s.kind in kinds_for(target)]
    base = rng.choice(pool)
    return base, mutate(base, rng, workspace)


def save_finding(folder: Path, target: str, seed: int, index: int, base: Seed, files: dict[str, bytes],
                 outcome: Outcome) -> Path:
    """Write a finding as ``folder/TARGET-SEED-INDEX/`` (its files and ``finding.json``)."""
    where = folder / f"{target}-{seed}-{index}"
    where.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        (where / name).parent.mkdir(parents=True, exist_ok=True)
        (where / name).write_bytes(data)
    def relative(text: str) -> str:   # no machine paths in a record that may be committed
        return text.replace(str(ROOT) + os.sep, "").replace(str(Path(tempfile.gettempdir())), "<tmp>")

    record = {"target": target, "seed": seed, "index": index, "sample": base.name, "exception": outcome.kind,
              "message": relative(outcome.message), "traceback": relative(outcome.trace),
              "replay": f"burnish bench fuzz --replay {where}"}
    (where / "finding.json").write_text(json.dumps(record, indent=1) + "\n")
    return where


def read_regression(folder: Path) -> tuple[str, dict[str, bytes]]:
    """(target, files) of a saved finding (``finding.json`` and the input files beside it)."""
    record = json.loads((folder / "finding.json").read_text())
    files = {path.relative_to(folder).as_posix(): path.read_bytes() for path in folder.rglob("*")
             if path.is_file() and path.name != "finding.json"}
    return record["target"], files


@dataclass
class Tally:
    inputs: int = 0
    ok: int = 0
    expected: int = 0
    findings: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def line(self, target: str) -> str:
        rate = self.inputs / self.seconds if self.seconds else 0.0
        return (f"{target:12s} inputs {self.inputs:6d}  loaded {self.ok:6d}  refused cleanly {self.expected:6d}  "
                f"unexpected {len(self.findings):3d}  ({self.seconds:.0f} s, {rate:.1f}/s)")


def fuzz(targets, count: int, seed: int, *, findings: Path | None = None, time_limit_s: float = DEFAULT_TIME_LIMIT_S,
         start: int = 0, progress: bool = False, on_finding=None, on_progress=None) -> dict[str, Tally]:
    """Run ``count`` inputs per target (indices ``start`` …); returns a :class:`Tally` per target.

    ``on_finding(line)`` is called for each finding, ``on_progress(line)`` every
    :data:`PROGRESS_EVERY` inputs with the running tally (so a long run that is stopped still
    leaves its counts in the log).
    """
    seeds = load_seeds()
    workspace = Workspace()
    tallies = {}
    try:
        for target in targets:
            tally = tallies[target] = Tally()
            began = time.perf_counter()
            indices = range(start, start + count)
            if progress:
                from tqdm import tqdm

                indices = tqdm(indices, desc=target, unit="input", leave=True)
            for index in indices:
                base, files = input_for(seeds, target, seed, index, workspace)
                outcome = check_one(target, workspace, files, time_limit_s)
                tally.inputs += 1
                if outcome.status == "ok":
                    tally.ok += 1
                elif outcome.status == "expected":
                    tally.expected += 1
                else:
                    tally.findings.append(f"{target} #{index} ({base.name}): {outcome.kind}: "
                                          f"{outcome.message.splitlines()[0] if outcome.message else ''}"[:300])
                    if findings is not None:
                        save_finding(findings, target, seed, index, base, files, outcome)
                    if on_finding is not None:
                        on_finding(tally.findings[-1])
                if on_progress is not None and tally.inputs % PROGRESS_EVERY == 0:
                    tally.seconds = time.perf_counter() - began
                    on_progress(tally.line(target))
            tally.seconds = time.perf_counter() - began
    finally:
        workspace.clear()
        workspace.close()
    return tallies
