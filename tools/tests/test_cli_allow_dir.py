"""``burnish --allow-dir DIR`` holds for one command: the next in-process call no longer has it.

samples/invalid/uri-escape.gltf reads ``../textures/delta-040-000.png``: refused by default, read
when samples/textures is allowed. Before --allow-dir was scoped, tools/tests/test_help_examples.py
(which runs its examples in-process, one with ``--allow-dir samples/textures``) made this sample
pass validation in every later test of the same process.
"""

from __future__ import annotations

from pathlib import Path

from burnish import cli

SAMPLES = Path(__file__).resolve().parents[2] / "samples"
ESCAPING = str(SAMPLES / "invalid" / "uri-escape.gltf")


def test_allow_dir_applies_to_its_command_only(capsys):
    assert cli.main(["--allow-dir", str(SAMPLES / "textures"), "validate", ESCAPING]) == 0
    assert cli.main(["validate", ESCAPING]) == 1
    assert "leaves the asset's folder" in capsys.readouterr().out
