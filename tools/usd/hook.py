"""Register the EXT_materials_scratched_anisotropy Sdr node as soon as a program uses usd-core.

``import burnish`` calls :func:`install`. usd-core is optional and takes a quarter of a second
to import, so burnish never imports it for commands that do not need it; instead:

- if ``pxr.Sdr`` is already imported, the node is registered at once;
- otherwise a meta path finder (:class:`PxrImportHook`) is put at the front of
  ``sys.meta_path``. It finds nothing itself: it asks the finders behind it for each
  ``pxr.<Module>`` spec and wraps the loader, so it learns when the *outermost* ``pxr``
  import of the thread finishes. If ``pxr.Sdr`` is loaded by then (``from pxr import Sdr``,
  and also ``from pxr import UsdShade``, which loads Sdr), or a module whose C++ side reads
  the Sdr registry (:data:`TRIGGERS`: UsdValidation, UsdImaging, UsdUtils), the node is
  registered and the finder removes itself.

Registering inside the import of ``pxr.Sdr`` itself would be too early: ``pxr.UsdShade``
imports Sdr halfway through its own initialization, and registration needs UsdShade. Waiting
for the outermost import to return avoids that.

A failed registration never breaks the user's import: it becomes a :class:`RuntimeWarning`
and ``register_shader_node()`` can be called again to see the error.
"""

from __future__ import annotations

import importlib.abc
import sys
import threading
import warnings

PXR_PREFIX = "pxr."
SDR_MODULE = "pxr.Sdr"
# Modules whose C++ side queries the Sdr registry (UsdValidation's ShaderSdrCompliance, Hydra's
# material networks, usdz packaging of shader assets) even when Python never imports pxr.Sdr.
TRIGGERS = (SDR_MODULE, "pxr.UsdShade", "pxr.UsdValidation", "pxr.UsdImaging", "pxr.UsdImagingGL",
            "pxr.UsdUtils")


def install() -> None:
    """Register now if usd-core's Sdr is loaded, else arm the one-shot import hook (idempotent)."""
    if any(name in sys.modules and not _initializing(name) for name in TRIGGERS):
        _register()
        return
    if not any(isinstance(finder, PxrImportHook) for finder in sys.meta_path):
        sys.meta_path.insert(0, PxrImportHook())


def _initializing(name: str) -> bool:
    spec = getattr(sys.modules.get(name), "__spec__", None)
    return bool(getattr(spec, "_initializing", False))


def _register() -> None:
    from burnish.tools.usd.registry import register_shader_node

    try:
        register_shader_node()
    except Exception as error:  # noqa: BLE001 - a broken install must not break `import pxr`
        warnings.warn(f"burnish could not register the EXT_materials_scratched_anisotropy Sdr node: {error}",
                      RuntimeWarning, stacklevel=3)


class PxrImportHook(importlib.abc.MetaPathFinder):
    """Watches ``pxr.<Module>`` imports; registers the node after the outermost one loads Sdr."""

    def __init__(self):
        self._local = threading.local()   # per-thread nesting depth of pxr module executions
        self._done = False

    def find_spec(self, fullname, path, target=None):
        if self._done or not fullname.startswith(PXR_PREFIX) or fullname.count(".") != 1:
            return None
        for finder in sys.meta_path:
            if finder is self or not hasattr(finder, "find_spec"):
                continue
            spec = finder.find_spec(fullname, path, target)
            if spec is not None:
                if spec.loader is not None and hasattr(spec.loader, "exec_module"):
                    spec.loader = _WatchingLoader(spec.loader, self)
                return spec
        return None

    def _enter(self) -> None:
        self._local.depth = getattr(self._local, "depth", 0) + 1

    def _leave(self) -> None:
        self._local.depth -= 1
        if self._local.depth or self._done or not any(name in sys.modules for name in TRIGGERS):
            return
        self._done = True
        try:
            sys.meta_path.remove(self)
        except ValueError:
            pass
        _register()


class _WatchingLoader(importlib.abc.Loader):
    """Delegates to the real loader and tells the hook when the module has executed."""

    def __init__(self, loader, hook: PxrImportHook):
        self._loader, self._hook = loader, hook

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module):
        self._hook._enter()
        try:
            self._loader.exec_module(module)
        finally:
            self._hook._leave()

    def __getattr__(self, name):  # get_resource_reader, is_package, get_code, ...
        return getattr(self._loader, name)
