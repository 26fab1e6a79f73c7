// Helpers that read checked values from tinygltf::Value, with JSON-pointer messages.
#pragma once

#include "scene.hpp"

#include <climits>
#include <cstdint>
#include <optional>
#include <string>

namespace tinygltf { class Value; }

namespace burnish::scene {

std::string typeName(const tinygltf::Value& v);
std::string describe(const tinygltf::Value& v);
std::string formatNumber(double x);
double number(const tinygltf::Value& v, const std::string& pointer, const std::string& allowed);
int integer(const tinygltf::Value& v, const std::string& pointer, int minimum, int maximum = INT32_MAX);
std::optional<TextureTransform> parseTextureTransform(const tinygltf::Value& info, const std::string& pointer, int& texCoord);
TextureRef parseTextureInfo(const tinygltf::Value& info, const std::string& pointer, int textureCount, bool withScale);
KhrAnisotropy parseKhrAnisotropy(const tinygltf::Value& object, const std::string& pointer, int textureCount);

}  // namespace burnish::scene
