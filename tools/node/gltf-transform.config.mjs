// For the gltf-transform command line: `gltf-transform --config tools/node/gltf-transform.config.mjs`
// registers EXT_materials_scratched_anisotropy next to the Khronos extensions, so that every
// command (copy, prune, dedup, resize, optimize, ...) keeps it.
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { ScratchedAnisotropyExtension } from './scratched-anisotropy.mjs';

export default { extensions: [...ALL_EXTENSIONS, ScratchedAnisotropyExtension] };
