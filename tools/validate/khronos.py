"""The Khronos glTF-Validator from Python: ``tools/node/validate.mjs`` run with Node.

The npm package ``gltf-validator`` is a library without a command line; the small Node script
validates files and prints the reports as JSON, and this module runs it (one Node process for
any number of files) and reads the reports. Node and the package come with
``scripts/dev.sh setup`` (``npm ci --prefix tools/node``).

Severities in a report: 0 error, 1 warning, 2 information, 3 hint. The validator does not know
``EXT_materials_scratched_anisotropy``, so a sample using it gets, as information only:
UNSUPPORTED_EXTENSION (the extension itself), UNUSED_MESH_TANGENT (the tangents serve our
extension, not a core normal texture) and UNUSED_OBJECT (a texture or TEXCOORD read only by our
extension). :data:`EXPECTED_INFOS` lists them.

Example
-------
>>> reports = validate(["samples/fig03-exponents.gltf"])     # doctest: +SKIP
>>> counts(reports[0])                                        # doctest: +SKIP
{'errors': 0, 'warnings': 0, 'infos': 7, 'hints': 0}
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

from burnish.errors import UsageError

NODE_DIR = Path(__file__).resolve().parents[1] / "node"
SCRIPT = NODE_DIR / "validate.mjs"
ERROR, WARNING, INFO, HINT = 0, 1, 2, 3
SEVERITY_NAMES = {ERROR: "error", WARNING: "warning", INFO: "info", HINT: "hint"}
EXPECTED_INFOS = frozenset({"UNSUPPORTED_EXTENSION", "UNUSED_MESH_TANGENT", "UNUSED_OBJECT"})
TIMEOUT_S = 300


def available() -> str | None:
    """None when the validator can run, else what is missing (for a message)."""
    if shutil.which("node") is None:
        return "Node.js is not installed (scripts/dev.sh setup installs Debian's nodejs and npm)"
    if not (NODE_DIR / "node_modules" / "gltf-validator").is_dir():
        return "the npm package gltf-validator is not installed (scripts/dev.sh setup runs npm ci --prefix tools/node)"
    return None


def validate(paths: list[str | Path]) -> list[dict]:
    """Khronos validation reports (parsed JSON), one per asset, in order.

    Raises
    ------
    UsageError
        Node or the package is missing, an asset cannot be read, or the script fails.
    """
    missing = available()
    if missing:
        raise UsageError(f"cannot run the Khronos glTF validator: {missing}")
    if not paths:
        return []
    try:
        run = subprocess.run([shutil.which("node"), str(SCRIPT), *map(str, paths)], capture_output=True,
                             timeout=TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        raise UsageError(f"the Khronos glTF validator did not finish in {TIMEOUT_S} s") from None
    if run.returncode != 0:
        raise UsageError(f"the Khronos glTF validator failed: {run.stderr.decode(errors='replace').strip()}")
    return json.loads(run.stdout)


def counts(report: dict) -> dict[str, int]:
    issues = report["issues"]
    return {"errors": issues["numErrors"], "warnings": issues["numWarnings"], "infos": issues["numInfos"],
            "hints": issues["numHints"]}


def messages(report: dict, max_severity: int = HINT) -> list[str]:
    """``severity CODE pointer: message`` for each issue of at most ``max_severity``."""
    return [f"{SEVERITY_NAMES[m['severity']]} {m['code']} {m.get('pointer', '')}: {m['message']}"
            for m in report["issues"]["messages"] if m["severity"] <= max_severity]


def unexpected(report: dict) -> list[str]:
    """Every error and warning, and information other than :data:`EXPECTED_INFOS`."""
    return [f"{SEVERITY_NAMES[m['severity']]} {m['code']} {m.get('pointer', '')}: {m['message']}"
            for m in report["issues"]["messages"]
            if m["severity"] <= WARNING or (m["severity"] == INFO and m["code"] not in EXPECTED_INFOS)]


def main(argv: list[str] | None = None) -> int:
    """``python -m burnish.tools.validate.khronos FILE...``: one summary line per file, then problems."""
    paths = sys.argv[1:] if argv is None else argv
    if not paths:
        print("usage: python -m burnish.tools.validate.khronos ASSET.gltf|ASSET.glb ...", file=sys.stderr)
        return 2
    try:
        reports = validate(paths)
    except UsageError as error:
        print(f"khronos_validator: {error}", file=sys.stderr)
        return 2
    failed = False
    for path, report in zip(paths, reports):
        c = counts(report)
        codes = sorted({m["code"] for m in report["issues"]["messages"] if m["severity"] == INFO})
        print(f"{path}: {c['errors']} errors, {c['warnings']} warnings, {c['infos']} infos "
              f"({', '.join(codes) or 'none'}), {c['hints']} hints")
        for line in messages(report, WARNING):
            print(f"  {line}")
        failed |= bool(c["errors"])
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
