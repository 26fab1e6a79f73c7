"""The fuzzer's inputs: the samples as seeds, and structure-aware mutations of JSON, bytes and USD text.

Part of :mod:`burnish.tools.fuzz` (its docstring says what each mutation does and why);
:mod:`burnish.tools.fuzz.targets` runs the readers on the inputs made here.
"""

from __future__ import annotations

import copy
import json
import random
import re
import struct
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "samples"
CANARY_NAME = "canary.txt"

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
