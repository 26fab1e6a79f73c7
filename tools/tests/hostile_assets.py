"""Builders of hostile assets for the hostile-file tests: a world with a canary outside the asset's folder.

Layout made by :func:`world` in a test's ``tmp_path``::

    canary.txt, canary.png, canary.bin   a random token, outside the asset's folder
    outside.usda                         a layer outside the folder whose Mesh carries the token
    asset/                               the asset's folder (the asset is written here)
    asset/out/                           where converters and renderers write

:func:`run_cli` runs ``burnish`` in a subprocess under ``strace`` (every file the process and
its children open is logged), with an address-space limit, and returns what the tests check:
the exit status, stdout + stderr, and the files opened.
"""

from __future__ import annotations

import json
import os
import resource
import secrets
import shutil
import struct
import subprocess
import sys
import zlib
from dataclasses import dataclass
from pathlib import Path

# The loaders' memory budget (burnish.scene.confine.MAX_DECODED_BYTES, 1 GiB) plus room for the
# interpreter with numpy, OpenImageIO and usd-core loaded (usd-core alone maps about 1.3 GB of
# address space on import, measured on this machine: VmPeak of `burnish validate x.usda`).
ADDRESS_SPACE_LIMIT = 3 << 30
# No honest run of these small assets takes more than a few seconds; past this it is a hang.
TIMEOUT_S = 120


@dataclass
class World:
    root: Path
    asset: Path
    out: Path
    token: str

    @property
    def canary(self) -> Path:
        return self.root / "canary.txt"


def world(tmp_path: Path) -> World:
    token = f"CANARY-{secrets.token_hex(12)}"
    root = tmp_path
    asset = root / "asset"
    (asset / "out").mkdir(parents=True)
    for name in ("canary.txt", "canary.png", "canary.bin"):
        (root / name).write_text(token * 64 + "\n")
    (root / "outside.usda").write_text(usda_mesh_layer(token))
    return World(root, asset, asset / "out", token)


# ------------------------------------------------------------------ glTF


def triangle_bin() -> bytes:
    positions = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    normals = struct.pack("<9f", *([0, 0, 1] * 3))
    return positions + normals


def gltf_triangle(buffer_uri: str = "tri.bin", byte_length: int = 72, image_uri: str | None = None) -> dict:
    """A triangle (POSITION, NORMAL), optionally with a base-colour texture from ``image_uri``."""
    document = {
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}}]}],
        "buffers": [{"uri": buffer_uri, "byteLength": byte_length}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"}],
    }
    if image_uri is not None:
        document["images"] = [{"uri": image_uri}]
        document["textures"] = [{"source": 0}]
        document["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        document["meshes"][0]["primitives"][0]["material"] = 0
        document["accessors"].append({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC2",
                                      "byteOffset": 0})
        document["bufferViews"][0]["byteStride"] = 12
        document["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 2
    return document


def write_gltf(folder: Path, document: dict, name: str = "scene.gltf", bin_data: bytes | None = None) -> Path:
    path = folder / name
    path.write_text(json.dumps(document))
    if bin_data is not None:
        (folder / "tri.bin").write_bytes(bin_data)
    return path


def png(width: int, height: int, channels: int = 3, *, pixels: bool = True) -> bytes:
    """An 8-bit PNG; ``pixels=False`` writes only the header chunks (a huge image that is not there)."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    colour = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    head = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, 0))
    if not pixels:
        return head + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")
    rows = b"".join(b"\0" + bytes([128]) * (width * channels) for _ in range(height))
    return head + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


# ------------------------------------------------------------------- USD


def usda_mesh_layer(token: str) -> str:
    return f'''#usda 1.0
(
    defaultPrim = "Leak"
)
def Xform "Leak" (
    customData = {{ string secret = "{token}" }}
)
{{
    def Mesh "LeakMesh"
    {{
        point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
        int[] faceVertexCounts = [3]
        int[] faceVertexIndices = [0, 1, 2]
    }}
}}
'''


def usda_stage(texture: str | None = "tex.png", *, layer_metadata: str = "", world_metadata: str = "",
               extra: str = "", shader_custom: str = "") -> str:
    """A Y-up metre stage: one triangle bound to a UsdPreviewSurface whose base colour reads ``texture``."""
    texture_input = f"asset inputs:file = @{texture}@" if texture is not None else ""
    return f'''#usda 1.0
(
    defaultPrim = "World"
    metersPerUnit = 1
    upAxis = "Y"
    {layer_metadata}
)
def Xform "World" (
    {world_metadata}
)
{{
    def Mesh "Tri" (
        prepend apiSchemas = ["MaterialBindingAPI"]
    )
    {{
        point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
        int[] faceVertexCounts = [3]
        int[] faceVertexIndices = [0, 1, 2]
        normal3f[] normals = [(0, 0, 1), (0, 0, 1), (0, 0, 1)] (interpolation = "vertex")
        texCoord2f[] primvars:st = [(0, 0), (1, 0), (0, 1)] (interpolation = "vertex")
        rel material:binding = </World/Mat>
    }}
    def Material "Mat"
    {{
        token outputs:surface.connect = </World/Mat/Surface.outputs:surface>
        def Shader "Surface"
        {{
            uniform token info:id = "UsdPreviewSurface"
            color3f inputs:diffuseColor.connect = </World/Mat/Tex.outputs:rgb>
            token outputs:surface
        }}
        def Shader "Tex"
        {{
            uniform token info:id = "UsdUVTexture"
            {texture_input}
            float2 inputs:st.connect = </World/Mat/Reader.outputs:result>
            float3 outputs:rgb
            {shader_custom}
        }}
        def Shader "Reader"
        {{
            uniform token info:id = "UsdPrimvarReader_float2"
            string inputs:varname = "st"
            float2 outputs:result
        }}
    }}
    {extra}
}}
'''


# ------------------------------------------------------------ subprocesses


@dataclass
class Run:
    returncode: int
    output: str
    opened: list[str]


def _limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE_LIMIT, ADDRESS_SPACE_LIMIT))


def run_cli(*args: str, cwd: Path, trace: Path) -> Run:
    """``burnish ARGS`` under strace, an address-space limit and a timeout (see the module docstring)."""
    strace = shutil.which("strace")
    assert strace, "strace is needed to trace the files a process opens (scripts/dev.sh setup installs it)"
    command = [strace, "-f", "-qq", "-e", "trace=open,openat,openat2", "-o", str(trace),
               sys.executable, "-m", "burnish", *args]
    environment = {**os.environ, "PYTHONFAULTHANDLER": "1"}
    result = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=TIMEOUT_S,
                            preexec_fn=_limit_memory, env=environment)
    opened = []
    for line in trace.read_text(errors="replace").splitlines():
        start = line.find('"')
        end = line.find('"', start + 1)
        if start >= 0 and end > start and "ENOENT" not in line:
            opened.append(line[start + 1:end])
    return Run(result.returncode, result.stdout + result.stderr, opened)


def run_python(code: str, *, cwd: Path, limit: int = ADDRESS_SPACE_LIMIT) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter under an address-space limit of ``limit`` bytes."""
    def preexec():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True,
                          timeout=TIMEOUT_S, preexec_fn=preexec)
