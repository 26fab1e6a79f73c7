"""pyproject.toml's explicit ``packages`` list agrees with the folders.

An editable install finds a sub-package that the list forgets (it maps whole folders), so the
omission shows only in a wheel, where the sub-package is missing. Two checks: every folder with
an ``__init__.py`` under a ``package-dir`` root is listed (tests are not installed), and every
listed package is a folder that exists (data folders such as ``schema/core`` included).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _config() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def _folder(package: str, package_dir: dict[str, str]) -> Path:
    """The repository folder of a dotted package, through the longest ``package-dir`` prefix."""
    prefix = max((name for name in package_dir if package == name or package.startswith(name + ".")), key=len)
    rest = package[len(prefix):].lstrip(".")
    return ROOT / package_dir[prefix] / Path(*rest.split(".")) if rest else ROOT / package_dir[prefix]


def test_every_code_folder_is_a_listed_package():
    config = _config()
    listed = set(config["packages"])
    missing = []
    for name, folder in config["package-dir"].items():
        for init in (ROOT / folder).rglob("__init__.py"):
            parts = init.parent.relative_to(ROOT / folder).parts
            if "tests" in parts or "node_modules" in parts:
                continue
            package = ".".join([name, *parts])
            if package not in listed:
                missing.append(f"{package} ({init.parent.relative_to(ROOT)})")
    assert not missing, "add to [tool.setuptools] packages in pyproject.toml: " + ", ".join(missing)


def test_every_listed_package_is_a_folder():
    config = _config()
    absent = [name for name in config["packages"] if not _folder(name, config["package-dir"]).is_dir()]
    assert not absent, f"listed in pyproject.toml but no such folder: {absent}"
    assert _folder("burnish.tools.usd", config["package-dir"]) == ROOT / "tools" / "usd"
