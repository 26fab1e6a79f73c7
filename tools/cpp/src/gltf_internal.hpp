// What the loader's three files share (not part of its interface, gltf_loader.hpp):
// gltf_document.cpp reads the file, checks it, runs tinygltf and reads accessors;
// gltf_materials.cpp converts materials, images and textures; gltf_nodes.cpp walks the node
// hierarchy into meshes, cameras and lights.
#pragma once

#include "gltf_loader.hpp"

#include <tiny_gltf.h>

#include <set>
#include <string>
#include <vector>

namespace burnish::scene {

inline const std::string kExtension = "EXT_materials_scratched_anisotropy";

// gltf_document.cpp
std::vector<double> readAccessor(const tinygltf::Model& model, int index, const std::string& pointer, int wantComponents,
                                 size_t& count);

// gltf_materials.cpp
Material convertMaterial(const tinygltf::Model& model, size_t index, std::vector<std::string>& warnings);
void convertImages(const tinygltf::Model& model, Scene& scene);

// gltf_nodes.cpp
Mat4 identity();
void visitNode(const tinygltf::Model& model, int index, const Mat4& parent, Scene& scene, std::set<int>& path, int depth);

}  // namespace burnish::scene
