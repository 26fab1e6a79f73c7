"""Every example in every ``burnish … --help`` runs as written.

The examples are collected from the parser tree (every command and subcommand's epilog: lines
starting with ``burnish`` or ``xvfb-run``, ``\\``-continued lines joined, the description after
two spaces dropped) and run in order in one temporary folder holding links to ``samples/`` and
``schema/``, so that an example may use what an earlier one wrote (``convert fig13.usda …``) and
nothing lands in the repository. What is changed, and only to keep the suite quick:

* image and map sizes become small (``--size`` 64, ``--scratch-size`` 64; render, reference
  render and view get a small ``--size`` when they have none; the gallery ``--scale 0.05``);
* ``burnish view`` runs under ``xvfb-run`` for two frames;
* a few examples that rewrite files in the repository or need another engine's images are not
  run; :data:`NOT_RUN` lists each with the test that covers it instead.

A failing example fails with its command line and output.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from burnish.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE_TIMEOUT_S = 180
# Examples start two spaces in; deeper lines are their descriptions (which may quote a command).
EXAMPLE_INDENT = 2
# Examples not run here, by their first words, with where they are covered instead.
NOT_RUN = {
    "burnish samples build": "rewrites samples/ in the repository (tools/tests/test_samples.py builds into tmp)",
    "burnish model vectors": "rewrites conformance/vectors/brdf.json (conformance/tests checks it is current)",
    "burnish conform regenerate": "rewrites conformance/references (minutes of CPU reference rendering)",
    "burnish conform check": "judges a full set of renders (rendering every case takes minutes); "
                             "conformance/tests run check",
    "burnish conform run": "renders every conformance case (minutes); conformance/tests run the runner",
    "burnish bench": "a benchmark (it prints timings; the figures are the point, not a pass)",
    "burnish model energy": "minutes of numerical integration (conformance/tests test the energy table)",
}
SMALL = "64"          # pixels per side of a render or a window (the viewer's minimum window)
SMALL_MAP = "128"     # texels of a scratch map: the brushed preset's longest pit is 112 texels


def examples() -> list[str]:
    """Every example command line of every --help, in parser order, without repeats."""
    found: dict[str, None] = {}

    def walk(parser):
        lines = (parser.epilog or "").splitlines()
        i, in_examples = 0, False
        while i < len(lines):
            line = lines[i].strip()
            if line.endswith("examples:"):
                in_examples = True
            elif not line:
                in_examples = False       # an "examples:" block ends at the first blank line
            elif in_examples and line.startswith(("burnish ", "xvfb-run ")) and \
                    len(lines[i]) - len(lines[i].lstrip()) <= EXAMPLE_INDENT:
                while line.endswith("\\") and i + 1 < len(lines):
                    i += 1
                    line = line[:-1].rstrip() + " " + lines[i].strip()
                found.setdefault(re.split(r"\s{2,}", line)[0], None)
            i += 1
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    walk(sub)

    walk(build_parser())
    return [e for e in found if "COMMAND" not in e]


def _command(example: str) -> str:
    words = shlex.split(example.split("|")[0].split(">")[0])
    if words[0] == "xvfb-run":
        words = words[words.index("burnish"):]
    return " ".join(words[:3])


def quick(example: str) -> str:
    """The example with small sizes (see the module docstring)."""
    example = example.split(" | ")[0]              # `| source` needs a fish shell: run what it pipes
    command = _command(example)
    example = re.sub(r"--size \d+ \d+", f"--size {SMALL} {SMALL}", example)
    example = re.sub(r"--size \d+", f"--size {SMALL_MAP if command.startswith('burnish scratches') else SMALL}",
                     example)
    example = re.sub(r"--scratch-size \d+", f"--scratch-size {SMALL_MAP}", example)
    if any(command.startswith(c) for c in ("burnish render", "burnish reference render", "burnish view")) \
            and "--size" not in example:
        example += f" --size {SMALL} {SMALL}"
    if command.startswith(("burnish material set", "burnish material import")) and "--scratch-preset" in example \
            and "--scratch-size" not in example:
        example += f" --scratch-size {SMALL_MAP}"
    if command.startswith("burnish samples render"):
        example += " --scale 0.05"
    if command.startswith("burnish view"):
        example = re.sub(r"--frames \d+", "", example.replace("xvfb-run -a ", "")) + " --frames 2"
        example = "xvfb-run -a -s '-screen 0 800x600x24' " + example
    return example


RUN = [e for e in examples() if not any(_command(e).startswith(prefix) or e.startswith(prefix)
                                        for prefix in NOT_RUN)]


def _expand(word: str, folder: Path) -> list[str]:
    """What a POSIX shell passes for one word: a quoted word loses its quotes and is not globbed
    (``'fig12*'`` reaches the command as ``fig12*``); an unquoted pattern becomes its sorted
    matches, or stays as written when nothing matches (bash without ``nullglob``)."""
    import glob

    if word[:1] in "'\"":
        return shlex.split(word)
    if any(c in word for c in "*?["):
        return sorted(glob.glob(word, root_dir=folder)) or [word]
    return [word]


def _run(command: str, folder: Path) -> tuple[int, str]:
    """Exit status and output of one example. Plain ``burnish`` commands run in this process
    (burnish.cli.main, with the shell's globbing done by glob): a Python start per example costs
    seconds on a loaded CI machine. The window examples run under xvfb-run in a subprocess."""
    import contextlib
    import io

    if command.startswith("xvfb-run"):
        env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
        result = subprocess.run(command, shell=True, cwd=folder, env=env, capture_output=True, text=True,
                                timeout=EXAMPLE_TIMEOUT_S)
        return result.returncode, result.stdout + result.stderr
    from burnish import cli

    command, _, redirect = command.partition(" > ")      # `burnish … > file`: stdout into the file
    words = []
    for word in shlex.split(command, posix=False)[1:]:
        words += _expand(word, folder)
    out, err = io.StringIO(), io.StringIO()
    previous = Path.cwd()
    os.chdir(folder)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = cli.main(words)
            except SystemExit as exit:          # argparse errors
                code = exit.code if isinstance(exit.code, int) else 1
    except Exception:                           # noqa: BLE001 - a traceback is a failed example
        import traceback

        return 1, out.getvalue() + err.getvalue() + traceback.format_exc()
    finally:
        os.chdir(previous)
    if redirect:
        (folder / redirect.strip()).write_text(out.getvalue(), encoding="utf-8")
    return code, out.getvalue() + err.getvalue()


def test_every_help_example_runs(tmp_path):
    """One test, in order, in one folder: later examples use what earlier ones wrote (and pytest-xdist
    must not spread them over workers)."""
    if shutil.which("xvfb-run") is None:
        pytest.fail("xvfb-run is needed for the burnish view examples (apt-get install xvfb xauth)")
    for name in ("samples", "schema"):
        (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / "out").mkdir()     # issue 10 makes render/convert create their output folder themselves
    failures = []
    for example in RUN:
        command = quick(example)
        code, output = _run(command, tmp_path)
        if code != 0:
            failures.append(f"$ {command}\n{output[-3000:]}")
    assert not failures, f"{len(failures)} of {len(RUN)} examples failed:\n\n" + "\n\n".join(failures)


def test_examples_are_found_and_every_skip_is_still_needed():
    """The collector finds the examples the issue names, and no entry of NOT_RUN is stale."""
    everything = examples()
    assert "burnish view samples/fig13-ashikhmin-shirley-object.gltf" in everything
    assert any(e.startswith("burnish material import") for e in everything)
    for prefix in NOT_RUN:
        assert any(_command(e).startswith(prefix) for e in everything), f"no example starts with {prefix!r}"


def test_examples_see_the_words_a_shell_would_pass(tmp_path):
    """The in-process runner globs as bash does: `conform render 'fig12*'` must reach the command as
    the pattern fig12* (a quoted word), not as an empty match list, which renders every case."""
    (tmp_path / "a1.png").write_bytes(b"")
    (tmp_path / "a2.png").write_bytes(b"")
    assert _expand("'fig12*'", tmp_path) == ["fig12*"]
    assert _expand('"two words"', tmp_path) == ["two words"]
    assert _expand("a*.png", tmp_path) == ["a1.png", "a2.png"]
    assert _expand("b*.png", tmp_path) == ["b*.png"]
    assert _expand("--size", tmp_path) == ["--size"]
