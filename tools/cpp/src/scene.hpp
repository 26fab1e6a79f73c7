// The scene model the C++ renderer consumes: what the tinygltf loader (gltf_document.cpp) reads
// from a glTF asset, with every default of glTF core, KHR_* and the extension applied and every
// node transform multiplied out (world space, glTF's right-handed, +Y up).
#pragma once

#include "burnish/burnish.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace burnish::scene {

using Vec3d = Vec3<double>;
using Mat4 = std::array<double, 16>;   // column-major, as glTF stores node matrices

// glTF sampler wrap modes (OpenGL enums).
constexpr int kRepeat = 10497, kClampToEdge = 33071, kMirroredRepeat = 33648;

// A decoded image: RGBA, values c / (2^b − 1) as stored (no colour conversion; the slot decides).
struct Image {
    int width = 0, height = 0, bits = 8;
    std::vector<float> rgba;           // width · height · 4, row 0 = top
};

struct Texture {
    int image = -1;
    int wrapS = kRepeat, wrapT = kRepeat;
};

// KHR_texture_transform: uv' = offset + R(−rotation) · diag(scale) · uv (spec §3.4).
struct TextureTransform {
    double offsetU = 0, offsetV = 0, rotation = 0, scaleU = 1, scaleV = 1;
};

// A textureInfo / normalTextureInfo as the material reads it.
struct TextureRef {
    int texture = -1;                   // -1: none
    int texCoord = 0;                   // after KHR_texture_transform.texCoord
    double scale = 1.0;                 // normalTextureInfo.scale or occlusion strength
    std::optional<TextureTransform> transform;
    explicit operator bool() const { return texture >= 0; }
};

struct ScratchedAnisotropy {
    Distribution distribution = Distribution::AshikhminShirley;
    double exponents[2] = {100.0, 100.0};
    double wardRoughness[2] = {0.2, 0.2};
    double rotation = 0.0;
    Deformation deformation = Deformation::Smooth;
    bool energyConserving = false;
    TextureRef scratch;                 // spec §3.4
};

struct KhrAnisotropy {
    double strength = 0.0, rotation = 0.0;
    TextureRef texture;
};

struct Material {
    std::string name;
    double baseColor[4] = {1, 1, 1, 1};
    TextureRef baseColorTexture;
    double metallic = 1.0, roughness = 1.0;
    TextureRef metallicRoughnessTexture;
    TextureRef normalTexture;
    TextureRef occlusionTexture;
    double emissive[3] = {0, 0, 0};
    TextureRef emissiveTexture;
    bool doubleSided = false;
    bool unlit = false;
    std::optional<ScratchedAnisotropy> extension;   // EXT_materials_scratched_anisotropy
    std::optional<KhrAnisotropy> anisotropy;        // KHR_materials_anisotropy
};

// One triangle list in world space.
struct Mesh {
    std::vector<Vec3d> positions, normals;
    std::vector<std::array<double, 4>> tangents;    // xyz, w = bitangent sign
    std::vector<std::vector<std::array<double, 2>>> texcoords;   // TEXCOORD_n
    std::vector<uint32_t> indices;                  // three per triangle
    int material = -1;                              // -1: glTF's default material
    std::string pointer;                            // /meshes/i/primitives/j, for messages
};

struct Camera {
    int node = -1;                      // glTF node index
    Mat4 world{};                       // the node's world matrix; looks down local −Z
    bool orthographic = false;
    double yfov = 0.8, aspect = 0.0;    // aspect 0: the image's
    double znear = 0.01, zfar = 0.0;    // zfar 0: infinite
    double xmag = 1.0, ymag = 1.0;
};

struct Light {
    enum class Type { Directional, Point, Spot } type = Type::Point;
    Vec3d position{}, direction{0, 0, -1};   // direction the light travels (local −Z)
    double color[3] = {1, 1, 1};
    double intensity = 1.0;             // lux (directional) or candela
    double range = 0.0;                 // 0: infinite
    double innerCone = 0.0, outerCone = 0.7853981633974483;
};

struct Scene {
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Image> images;
    std::vector<Camera> cameras;        // camera nodes in scene order
    std::vector<Light> lights;
    std::vector<std::string> warnings;
};

}  // namespace burnish::scene
