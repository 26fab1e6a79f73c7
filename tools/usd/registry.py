"""Registration of the EXT_materials_scratched_anisotropy Sdr shader node in the running process.

``schema/usd/plugInfo.json`` declares a Plug *resource* plugin that names the
shader definition file, ``schema/usd/shaderDefs.usda``. Registering a resource
plugin does not make a node visible to ``Sdr.Registry()``: only discovery
plugins feed the registry, and the built-in ones read their own folders. So
:func:`register_shader_node` registers the plugin with Plug (so tools can find
the definition through it), turns the definition's Shader prim into discovery
results with ``UsdShade.ShaderDefUtils.GetDiscoveryResults`` and hands those to
``Sdr.Registry().AddDiscoveryResult``.

Without Python, the same node can come from Sdr's filesystem discovery:
``PXR_SDR_FS_PLUGIN_SEARCH_PATHS=<schema/usd/sdr>`` and
``PXR_SDR_FS_PLUGIN_ALLOWED_EXTS=usda`` (usd-core 26.11; the older
``PXR_NDR_*`` names are no longer read). That node has an empty source type.

usd-core is imported inside the function: importing this module costs nothing.
"""

from __future__ import annotations

import threading

from burnish.errors import UsageError
from burnish.schema import SHADER_DEFS, USD

NODE_ID = "EXT_materials_scratched_anisotropy"
# Source type of the registered node; the same token as the Material's render
# context (outputs:scratchedAnisotropy:surface), per CONTRACT.md "USD binding".
SOURCE_TYPE = "scratchedAnisotropy"
RENDER_CONTEXT = "scratchedAnisotropy"
PLUGIN_NAME = "burnishScratchedAnisotropy"  # the "Name" in schema/usd/plugInfo.json
PLUGIN_SHADER_DEFS_KEY = "ShaderDefs"        # Info key listing the definition files

_LOCK = threading.RLock()  # re-entrant: the import hook may call in while an import runs here


def _import_pxr():
    try:
        from pxr import Plug, Sdr, Usd, UsdShade
    except ImportError as error:
        raise UsageError("USD support needs usd-core: pip install 'burnish[usd]'") from error
    return Plug, Sdr, Usd, UsdShade


def shader_defs_path() -> str:
    """The shader definition file, found through the resource plugin of ``schema/usd/plugInfo.json``.

    Registers that plugin with Plug on first use. When a plugin of the same name
    is already registered (say through ``PXR_PLUGINPATH_NAME``), its file is used.
    """
    Plug, _, _, _ = _import_pxr()
    registry = Plug.Registry()
    plugin = registry.GetPluginWithName(PLUGIN_NAME)
    if plugin is None:
        registry.RegisterPlugins(str(USD))  # Plug needs an absolute path; USD is one
        plugin = registry.GetPluginWithName(PLUGIN_NAME)
    if plugin is None:  # plugInfo.json missing from the installation
        return str(SHADER_DEFS)
    name = plugin.metadata.get(PLUGIN_SHADER_DEFS_KEY, [SHADER_DEFS.name])[0]
    return plugin.FindPluginResource(name) or str(SHADER_DEFS)


def register_shader_node():
    """Make the ``EXT_materials_scratched_anisotropy`` node visible to ``Sdr.Registry()``.

    Idempotent and thread-safe: the second call returns the node the first one
    registered (``AddDiscoveryResult`` itself would add a duplicate).

    Returns
    -------
    pxr.Sdr.ShaderNode
        The node, with identifier ``EXT_materials_scratched_anisotropy`` and
        source type ``scratchedAnisotropy``.

    Raises
    ------
    UsageError
        usd-core is not installed.
    RuntimeError
        The definition file does not yield a valid node (a broken installation).
    """
    _, Sdr, Usd, UsdShade = _import_pxr()
    with _LOCK:
        registry = Sdr.Registry()
        node = registry.GetShaderNodeByIdentifierAndType(NODE_ID, SOURCE_TYPE)
        if node:
            return node
        path = shader_defs_path()
        stage = Usd.Stage.Open(path)
        shader = UsdShade.Shader(stage.GetPrimAtPath(f"/{NODE_ID}")) if stage else None
        if not shader:
            raise RuntimeError(f"{path} has no Shader prim /{NODE_ID}")
        # usd-core 25.x and later name it GetDiscoveryResults; before Ndr merged
        # into Sdr it was GetNodeDiscoveryResults.
        discover = getattr(UsdShade.ShaderDefUtils, "GetDiscoveryResults", None) \
            or UsdShade.ShaderDefUtils.GetNodeDiscoveryResults
        results = discover(shader, stage.GetRootLayer().realPath)
        for result in results:
            if result.sourceType == SOURCE_TYPE:
                registry.AddDiscoveryResult(result)
        node = registry.GetShaderNodeByIdentifierAndType(NODE_ID, SOURCE_TYPE)
        if not node:
            raise RuntimeError(f"{path} did not yield a valid Sdr node {NODE_ID} of source type {SOURCE_TYPE}")
        return node
