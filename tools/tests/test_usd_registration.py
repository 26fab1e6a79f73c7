"""Tests that ``import burnish`` makes the node visible to Sdr, and that ``burnish usd env`` does for other tools.

Each test runs a fresh interpreter: registration is process state, and the import hook must be
seen working from a clean start (burnish imported before or after usd-core, Sdr imported
directly or through UsdShade or UsdValidation).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from burnish.tools.usd.cli import ALLOWED_EXTS, SEARCH_PATHS, usd_environment
from burnish.tools.usd.registry import NODE_ID

# The node's typed inputs, a few of CONTRACT.md's (test_usd_schema.py checks them all).
TYPED_INPUTS = {"exponents": "float2", "energyConserving": "bool", "diffuseColor": "color3f", "distribution": "token"}
PROBE = f"""
import json, sys
from pxr import Sdr
node = Sdr.Registry().GetShaderNodeByIdentifier({NODE_ID!r})
types = {{name: str(node.GetShaderInput(name).GetTypeAsSdfType().GetSdfType()) for name in {sorted(TYPED_INPUTS)!r}}} \\
    if node else {{}}
print(json.dumps({{"found": bool(node), "types": types, "sourceType": node.GetSourceType() if node else None,
                  "burnish": "burnish" in sys.modules}}))
"""


def run_python(code: str, env: dict | None = None) -> dict:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env=env if env is not None else {k: v for k, v in os.environ.items()
                                                           if not k.startswith("PXR_SDR_FS_")})
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("first", [
    "import burnish",                                             # hook armed, then Sdr imported by PROBE
    "import burnish\nfrom pxr import UsdShade",                   # Sdr arrives inside UsdShade's import
    "from pxr import Sdr\nimport burnish",                        # usd-core first: registered at once
    "import burnish\nfrom pxr import Usd, UsdValidation",         # C++-only users of the registry
], ids=["burnish-then-sdr", "through-usdshade", "pxr-first", "through-usdvalidation"])
def test_import_burnish_makes_the_node_visible_to_sdr_with_typed_inputs(first):
    result = run_python(first + "\n" + PROBE)
    assert result["found"] and result["burnish"]
    assert result["types"] == TYPED_INPUTS
    assert result["sourceType"] == "scratchedAnisotropy"


def test_import_burnish_does_not_import_usd_core():
    result = run_python("import json, sys\nimport burnish\n"
                        "print(json.dumps({'pxr': any(m == 'pxr' or m.startswith('pxr.') for m in sys.modules)}))")
    assert result == {"pxr": False}


def test_registration_happens_once_however_often_sdr_is_imported():
    code = ("import json\nimport burnish\nfrom pxr import Sdr\nimport importlib\nfrom pxr import UsdShade\n"
            "from burnish.tools.usd.registry import register_shader_node\nregister_shader_node()\n"
            f"nodes = [n for n in Sdr.Registry().GetShaderNodesByIdentifier({NODE_ID!r}) "
            "if n.GetSourceType() == 'scratchedAnisotropy']\nprint(json.dumps({'count': len(nodes)}))")
    assert run_python(code) == {"count": 1}


def test_usd_env_variables_make_the_node_discoverable_without_burnish(tmp_path):
    """The sh output of `burnish usd env`, eval'd, lets a plain usd-core process find the node."""
    clean = {k: v for k, v in os.environ.items() if not k.startswith("PXR_SDR_FS_")}
    script = tmp_path / "probe.py"
    script.write_text(PROBE, encoding="utf-8")
    command = (f'eval "$("{sys.executable}" -m burnish usd env)" && '
               f'"{sys.executable}" -S -c "import sys; sys.path.extend({[p for p in sys.path if p]!r}); '
               f'exec(open({str(script)!r}).read())"')
    done = subprocess.run(["bash", "-c", command], capture_output=True, text=True, timeout=120, env=clean)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.strip().splitlines()[-1])
    # -S skips site-packages' .pth files, so burnish's editable hook never runs: the variables alone did it.
    assert result["found"] and not result["burnish"] and result["sourceType"] == ""
    assert result["types"] == TYPED_INPUTS


def test_usd_env_json_lists_both_variables_and_keeps_existing_values():
    values = usd_environment({SEARCH_PATHS: "/opt/shaders", ALLOWED_EXTS: "osl"})
    assert values[SEARCH_PATHS].endswith(os.pathsep + "/opt/shaders")
    assert values[SEARCH_PATHS].split(os.pathsep)[0].endswith(os.path.join("schema", "usd", "sdr"))
    assert values[ALLOWED_EXTS] == "osl,usda"
    done = subprocess.run([sys.executable, "-m", "burnish", "usd", "env", "--shell", "json"], capture_output=True,
                          text=True, timeout=120, env={k: v for k, v in os.environ.items()
                                                       if not k.startswith("PXR_SDR_FS_")})
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == usd_environment({})
