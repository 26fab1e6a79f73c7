"""burnish: the EXT_materials_scratched_anisotropy extension, its reference model and tools.

Layout inside the installed package (the repository folders in brackets):

- ``burnish`` itself (``burnish/``): the ``burnish`` command (:mod:`.cli`), the scene model and
  its glTF/USD loaders (:mod:`.scene`), and what every room writes with (:mod:`.png`,
  :mod:`.exr`, :mod:`.outputs`, :mod:`.errors`).
- ``burnish.conformance`` (``conformance/``): the float64 numpy reference model (the executable
  definition of the spec), the CPU reference renderer, the conformance cases and runner.
- ``burnish.tools`` (``tools/``): validate, usd, scratches, material, samples, bench (one
  sub-package per concern; ``tools/__init__.py`` lists them).
- ``burnish.viewer`` (``viewer/``): the moderngl reference viewer.
- ``burnish.schema`` (``schema/``): JSON Schema and USD shader definitions.
"""

__version__ = "0.1.0"

EXTENSION_NAME = "EXT_materials_scratched_anisotropy"

# Make the extension's Sdr shader node visible to usd-core in this process, without importing
# usd-core: registers now if pxr.Sdr is loaded, else once it is (burnish.tools.usd.hook).
from burnish.tools.usd.hook import install as _install_usd_hook  # noqa: E402

_install_usd_hook()
del _install_usd_hook
