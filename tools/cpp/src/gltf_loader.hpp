// Loads a glTF 2.0 asset (.gltf or .glb) with tinygltf into the scene model (scene.hpp),
// applying the extension's defaults, validation rules (spec §7.2) and fallbacks (spec §3.9).
// Errors name the file and the JSON pointer: "samples/x.gltf: /materials/0/...: message (allowed: ...)".
#pragma once

#include "scene.hpp"

#include <stdexcept>
#include <string>

namespace tinygltf { class Value; }

namespace burnish::scene {

struct LoadError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Limits that keep hostile input from exhausting memory (a refusal, never an allocation attempt).
constexpr size_t kMaxFileBytes = size_t(1) << 29;     // 512 MiB: far above any conformance asset
constexpr int kMaxImageSide = 16384;                   // as burnish.scene's environment limit
constexpr size_t kMaxImagePixels = size_t(1) << 26;    // 64 Mpixel = 1 GiB of RGBA float
constexpr int kMaxNodeDepth = 256;                     // node hierarchy depth (cycles are refused)

// Loads and validates an asset. Throws LoadError with the first error.
Scene loadGltf(const std::string& path);

// Validates a bare extension object or a material holding one (schema/examples/*.json).
// Returns the warnings; throws LoadError with the first error ("FILE: /pointer: message").
std::vector<std::string> validateExtensionJsonFile(const std::string& path);

// The extension object's parser and checks (spec §2 properties, §7.1 schema, §7.2 warnings).
// pointer: the object's JSON pointer; textureCount: bounds scratchTexture.index (-1: unchecked).
ScratchedAnisotropy parseScratchedAnisotropy(const tinygltf::Value& object, const std::string& pointer,
                                             int textureCount, std::vector<std::string>& warnings);

}  // namespace burnish::scene
