// glTF loading with tinygltf: container and JSON checks first (so that hostile input is refused
// before tinygltf parses it), then tinygltf with file access confined to the asset's folder and
// a size-checked image decoder, then the scene model with the extension's rules (spec §3, §7.2).
// This file: the document (the file, the GLB container, the URI and extension-list checks,
// tinygltf and its callbacks, accessors); gltf_materials.cpp and gltf_nodes.cpp convert the model.

#include "gltf_internal.hpp"
#include "material_values.hpp"

#include <nlohmann/json.hpp>
#include <stb_image.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

namespace fs = std::filesystem;

namespace burnish::scene {

namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;       // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;      // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;       // "BIN\0"

std::vector<unsigned char> readFile(const std::string& path, const std::string& label)
{
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw LoadError(label + ": is a folder, not a glTF asset");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw LoadError(label + ": file not found or not readable");
    in.seekg(0, std::ios::end);
    std::streamoff size = in.tellg();
    if (size < 0) throw LoadError(label + ": cannot read");
    if (size_t(size) > kMaxFileBytes) {
        throw LoadError(label + ": is " + std::to_string(size) + " bytes (allowed: up to " + std::to_string(kMaxFileBytes) + ")");
    }
    std::vector<unsigned char> bytes(static_cast<size_t>(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) throw LoadError(label + ": cannot read");
    return bytes;
}

uint32_t u32(const std::vector<unsigned char>& b, size_t at)
{
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
}

// The GLB container (glTF 2.0 §4.4): header, JSON chunk, optional BIN chunk, all in bounds.
// Returns the JSON text.
std::string checkGlb(const std::vector<unsigned char>& b, const std::string& file)
{
    auto at = [&](size_t offset) { return file + ": byte offset " + std::to_string(offset) + ": "; };
    if (b.size() < 12) throw LoadError(at(b.size()) + "file ends here but a GLB header needs 12 bytes (truncated)");
    if (u32(b, 0) != kGlbMagic) throw LoadError(at(0) + "not a GLB file (the magic is not \"glTF\")");
    if (u32(b, 4) != 2) throw LoadError(at(4) + "GLB version " + std::to_string(u32(b, 4)) + " (allowed: 2)");
    size_t declared = u32(b, 8);
    if (declared > b.size()) {
        throw LoadError(at(b.size()) + "file ends here but the GLB header declares " + std::to_string(declared) + " bytes (truncated)");
    }
    if (b.size() < 20) throw LoadError(at(12) + "file ends inside the JSON chunk header (truncated)");
    size_t jsonLength = u32(b, 12);
    if (u32(b, 16) != kChunkJson) throw LoadError(at(16) + "the first chunk is not a JSON chunk");
    if (jsonLength > declared - 20) {
        throw LoadError(at(20) + "JSON chunk declares " + std::to_string(jsonLength) + " bytes but only " +
                        std::to_string(declared - 20) + " remain (truncated)");
    }
    size_t next = 20 + jsonLength;
    if (next + 8 <= declared) {
        size_t binLength = u32(b, next);
        if (u32(b, next + 4) == kChunkBin && binLength > declared - next - 8) {
            throw LoadError(at(next) + "BIN chunk declares " + std::to_string(binLength) + " bytes but only " +
                            std::to_string(declared - next - 8) + " remain (truncated)");
        }
    }
    return std::string(reinterpret_cast<const char*>(b.data()) + 20, jsonLength);
}

std::string percentDecode(const std::string& s)
{
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
            out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

// Every external URI must stay in the asset's folder (spec §7.2 via burnish validate): no
// absolute paths, no schemes other than data:, no '..' segment.
void checkUris(const nlohmann::json& doc, const std::string& file)
{
    for (const char* array : {"images", "buffers"}) {
        if (!doc.contains(array) || !doc[array].is_array()) continue;
        for (size_t i = 0; i < doc[array].size(); ++i) {
            const nlohmann::json& item = doc[array][i];
            if (!item.is_object() || !item.contains("uri")) continue;
            std::string pointer = "/" + std::string(array) + "/" + std::to_string(i) + "/uri";
            if (!item["uri"].is_string()) throw LoadError(file + ": " + pointer + ": expected a string");
            std::string uri = item["uri"].get<std::string>();
            if (uri.rfind("data:", 0) == 0) continue;
            std::string path = percentDecode(uri);
            std::string why;
            if (path.empty()) why = "is empty";
            else if (path[0] == '/' || path[0] == '\\') why = "is an absolute path";
            else if (path.find(':') != std::string::npos) why = "names a scheme or drive";
            else if (path.find('\\') != std::string::npos) why = "has a backslash";
            else {
                size_t start = 0;
                while (start <= path.size()) {
                    size_t end = path.find('/', start);
                    if (end == std::string::npos) end = path.size();
                    if (path.compare(start, end - start, "..") == 0) {
                        why = "leaves the asset's folder (a '..' segment)";
                        break;
                    }
                    start = end + 1;
                }
            }
            if (!why.empty()) {
                throw LoadError(file + ": " + pointer + ": uri '" + uri + "' " + why +
                                ", which is refused (allowed: data: URIs and relative paths inside the asset's folder)");
            }
        }
    }
}

void checkExtensionLists(const nlohmann::json& doc, const std::string& file)
{
    if (doc.contains("extensionsRequired") && doc["extensionsRequired"].is_array()) {
        const auto& required = doc["extensionsRequired"];
        for (size_t i = 0; i < required.size(); ++i) {
            if (required[i] == kExtension) {
                throw LoadError(file + ": /extensionsRequired/" + std::to_string(i) + ": " + kExtension +
                                " must not be required: renderers that do not know it fall back to the core material "
                                "(allowed: list it in extensionsUsed only)");
            }
        }
    }
}

// ------------------------------------------------------------------ tinygltf callbacks

struct Confinement {
    fs::path root;                      // canonical folder of the asset
    size_t budget = kMaxFileBytes;      // bytes all external files may still take
};

bool fileExists(const std::string& path, void*)
{
    std::error_code ec;
    return fs::is_regular_file(path, ec);
}

std::string expandFilePath(const std::string& path, void*)
{
    return path;                        // no shell expansion (tinygltf's default uses wordexp)
}

bool readConfined(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user)
{
    auto* c = static_cast<Confinement*>(user);
    std::error_code ec;
    fs::path real = fs::weakly_canonical(path, ec);
    if (ec) {
        *err = "cannot resolve '" + path + "'";
        return false;
    }
    auto rel = real.lexically_relative(c->root);
    if (rel.empty() || *rel.begin() == "..") {
        *err = "'" + path + "' resolves outside the asset's folder (refused)";
        return false;
    }
    std::ifstream in(real, std::ios::binary);
    if (!in) {
        *err = "cannot read '" + path + "'";
        return false;
    }
    in.seekg(0, std::ios::end);
    std::streamoff size = in.tellg();
    if (size < 0 || size_t(size) > c->budget) {
        *err = "'" + path + "' is larger than the remaining file budget";
        return false;
    }
    c->budget -= size_t(size);
    out->resize(size_t(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char*>(out->data()), size)) {
        *err = "cannot read '" + path + "'";
        return false;
    }
    return true;
}

bool writeRefused(std::string* err, const std::string&, const std::vector<unsigned char>&, void*)
{
    *err = "writing is not supported";
    return false;
}

// PNG/JPEG decoding with the size checked from the header before any pixel is allocated.
bool decodeImage(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                 const unsigned char* bytes, int size, void*)
{
    int w = 0, h = 0, comp = 0;
    std::string where = "/images/" + std::to_string(index);
    if (!stbi_info_from_memory(bytes, size, &w, &h, &comp)) {
        *err = where + ": cannot decode the image: " + (stbi_failure_reason() ? stbi_failure_reason() : "unknown format");
        return false;
    }
    if (w <= 0 || h <= 0 || w > kMaxImageSide || h > kMaxImageSide || size_t(w) * size_t(h) > kMaxImagePixels) {
        *err = where + ": image is " + std::to_string(w) + " × " + std::to_string(h) + " pixels (allowed: sides up to " +
               std::to_string(kMaxImageSide) + ", " + std::to_string(kMaxImagePixels) + " pixels in all)";
        return false;
    }
    bool sixteen = stbi_is_16_bit_from_memory(bytes, size) != 0;
    void* data = sixteen ? static_cast<void*>(stbi_load_16_from_memory(bytes, size, &w, &h, &comp, 4))
                         : static_cast<void*>(stbi_load_from_memory(bytes, size, &w, &h, &comp, 4));
    if (data == nullptr) {
        *err = where + ": cannot decode the image: " + (stbi_failure_reason() ? stbi_failure_reason() : "unknown error");
        return false;
    }
    size_t byteCount = size_t(w) * size_t(h) * 4 * (sixteen ? 2 : 1);
    image->width = w;
    image->height = h;
    image->component = 4;
    image->bits = sixteen ? 16 : 8;
    image->pixel_type = sixteen ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image.assign(static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + byteCount);
    stbi_image_free(data);
    return true;
}

}  // namespace

// ------------------------------------------------------------------ accessors

// Reads an accessor into doubles, checking every bound (accessor, buffer view, buffer).
std::vector<double> readAccessor(const tinygltf::Model& model, int index, const std::string& pointer, int wantComponents,
                                 size_t& count)
{
    if (index < 0 || size_t(index) >= model.accessors.size()) {
        throw LoadError(pointer + ": " + std::to_string(index) + " is not an accessor index (the asset has " +
                        std::to_string(model.accessors.size()) + ")");
    }
    const tinygltf::Accessor& acc = model.accessors[size_t(index)];
    std::string ap = "/accessors/" + std::to_string(index);
    if (acc.sparse.isSparse) throw LoadError(ap + "/sparse: sparse accessors are not supported by this loader");
    int components = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
    if (components != wantComponents) {
        throw LoadError(ap + "/type: has " + std::to_string(components) + " components, " + pointer + " needs " +
                        std::to_string(wantComponents));
    }
    int componentSize = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
    if (componentSize <= 0) throw LoadError(ap + "/componentType: " + std::to_string(acc.componentType) + " is not a glTF component type");
    count = acc.count;
    std::vector<double> out(count * size_t(components), 0.0);
    if (acc.bufferView < 0) return out;   // glTF: an accessor without a buffer view is all zeros
    if (size_t(acc.bufferView) >= model.bufferViews.size()) throw LoadError(ap + "/bufferView: out of range");
    const tinygltf::BufferView& view = model.bufferViews[size_t(acc.bufferView)];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) {
        throw LoadError("/bufferViews/" + std::to_string(acc.bufferView) + "/buffer: out of range");
    }
    const std::vector<unsigned char>& data = model.buffers[size_t(view.buffer)].data;
    size_t elementSize = size_t(componentSize) * size_t(components);
    size_t stride = view.byteStride ? view.byteStride : elementSize;
    if (stride < elementSize) throw LoadError("/bufferViews/" + std::to_string(acc.bufferView) + "/byteStride: smaller than one element");
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
        throw LoadError("/bufferViews/" + std::to_string(acc.bufferView) + ": extends past the end of its buffer");
    }
    if (count > 0) {
        if (acc.byteOffset > view.byteLength || (count - 1) > (view.byteLength - acc.byteOffset) / stride ||
            acc.byteOffset + (count - 1) * stride + elementSize > view.byteLength) {
            throw LoadError(ap + ": " + std::to_string(count) + " elements do not fit in buffer view " + std::to_string(acc.bufferView));
        }
    }
    const unsigned char* base = data.data() + view.byteOffset + acc.byteOffset;
    for (size_t e = 0; e < count; ++e) {
        const unsigned char* p = base + e * stride;
        for (int c = 0; c < components; ++c) {
            const unsigned char* q = p + size_t(c) * size_t(componentSize);
            double v = 0;
            switch (acc.componentType) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, q, 4); v = f; break; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = acc.normalized ? *q / 255.0 : *q; break;
            case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t s; std::memcpy(&s, q, 1); v = acc.normalized ? std::max(s / 127.0, -1.0) : s; break; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; std::memcpy(&s, q, 2); v = acc.normalized ? s / 65535.0 : s; break; }
            case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t s; std::memcpy(&s, q, 2); v = acc.normalized ? std::max(s / 32767.0, -1.0) : s; break; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t s; std::memcpy(&s, q, 4); v = s; break; }
            default: throw LoadError(ap + "/componentType: " + std::to_string(acc.componentType) + " is not supported");
            }
            if (!std::isfinite(v)) throw LoadError(ap + ": element " + std::to_string(e) + " is not finite");
            out[e * size_t(components) + size_t(c)] = v;
        }
    }
    return out;
}

Scene loadGltf(const std::string& path)
{
    std::vector<unsigned char> bytes = readFile(path, path);
    bool glb = bytes.size() >= 4 && u32(bytes, 0) == kGlbMagic;
    std::string json = glb ? checkGlb(bytes, path) : std::string(bytes.begin(), bytes.end());
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(json);
    } catch (const nlohmann::json::exception& e) {
        throw LoadError(path + ": JSON: " + e.what() + " (allowed: JSON with finite numbers; NaN, Infinity and overflowing literals are refused)");
    }
    if (!doc.is_object()) throw LoadError(path + ": JSON: the top level is not an object");
    checkExtensionLists(doc, path);
    checkUris(doc, path);

    std::error_code ec;
    fs::path folder = fs::path(path).parent_path();
    Confinement confinement{fs::weakly_canonical(folder.empty() ? fs::path(".") : folder, ec)};
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks({&fileExists, &expandFilePath, &readConfined, &writeRefused, &confinement});
    loader.SetImageLoader(&decodeImage, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    std::string base = folder.empty() ? "." : folder.string();
    bool ok = glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), base)
                  : loader.LoadASCIIFromString(&model, &err, &warn, json.data(), unsigned(json.size()), base);
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        throw LoadError(path + ": tinygltf: " + (err.empty() ? std::string("cannot load") : err));
    }
    Scene scene;
    try {
        for (size_t i = 0; i < model.materials.size(); ++i) scene.materials.push_back(convertMaterial(model, i, scene.warnings));
        convertImages(model, scene);
        int sceneIndex = model.defaultScene >= 0 ? model.defaultScene : 0;
        std::set<int> pathSet;
        if (!model.scenes.empty()) {
            if (size_t(sceneIndex) >= model.scenes.size()) throw LoadError("/scene: not a scene index");
            for (int root : model.scenes[size_t(sceneIndex)].nodes) visitNode(model, root, identity(), scene, pathSet, 0);
        }
    } catch (const LoadError& e) {
        throw LoadError(path + ": " + e.what());
    }
    for (std::string& w : scene.warnings) w = path + ": " + w;
    return scene;
}

namespace {
tinygltf::Value toValue(const nlohmann::json& j)
{
    if (j.is_object()) {
        tinygltf::Value::Object o;
        for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = toValue(*it);
        return tinygltf::Value(o);
    }
    if (j.is_array()) {
        tinygltf::Value::Array a;
        for (const auto& x : j) a.push_back(toValue(x));
        return tinygltf::Value(a);
    }
    if (j.is_boolean()) return tinygltf::Value(j.get<bool>());
    if (j.is_number_integer() || j.is_number_unsigned()) {
        double d = j.get<double>();
        if (d >= INT32_MIN && d <= INT32_MAX) return tinygltf::Value(int(d));
        return tinygltf::Value(d);
    }
    if (j.is_number_float()) return tinygltf::Value(j.get<double>());
    if (j.is_string()) return tinygltf::Value(j.get<std::string>());
    return tinygltf::Value();
}
}  // namespace

std::vector<std::string> validateExtensionJsonFile(const std::string& path)
{
    std::vector<unsigned char> bytes = readFile(path, path);
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(bytes.begin(), bytes.end());
    } catch (const nlohmann::json::exception& e) {
        throw LoadError(path + ": JSON: " + e.what() + " (allowed: JSON with finite numbers; NaN, Infinity and overflowing literals are refused)");
    }
    std::vector<std::string> warnings;
    try {
        if (doc.is_object() && doc.contains("extensions") && doc["extensions"].is_object() && doc["extensions"].contains(kExtension)) {
            parseScratchedAnisotropy(toValue(doc["extensions"][kExtension]), "/extensions/" + kExtension, -1, warnings);
        } else {
            parseScratchedAnisotropy(toValue(doc), "", -1, warnings);
        }
    } catch (const LoadError& e) {
        throw LoadError(path + ": " + e.what());
    }
    for (std::string& w : warnings) w = path + ": " + w;
    return warnings;
}

}  // namespace burnish::scene
