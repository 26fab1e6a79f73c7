// glTF loading with tinygltf: container and JSON checks first (so that hostile input is refused
// before tinygltf parses it), then tinygltf with file access confined to the asset's folder and
// a size-checked image decoder, then the scene model with the extension's rules (spec §3, §7.2).

#include "gltf_loader.hpp"
#include "material_values.hpp"

#include <nlohmann/json.hpp>
#include <stb_image.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

namespace fs = std::filesystem;

namespace burnish::scene {

namespace {

const std::string kExtension = "EXT_materials_scratched_anisotropy";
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

// ------------------------------------------------------------------ model → scene

using Mat3 = std::array<double, 9>;   // column-major

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 multiply(const Mat4& a, const Mat4& b)
{
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[k * 4 + rr] * b[c * 4 + k];
            r[c * 4 + rr] = s;
        }
    return r;
}

Mat4 nodeMatrix(const tinygltf::Node& node, const std::string& pointer)
{
    for (double x : node.matrix)
        if (!std::isfinite(x)) throw LoadError(pointer + "/matrix: not finite");
    if (node.matrix.size() == 16) {
        Mat4 m;
        std::copy(node.matrix.begin(), node.matrix.end(), m.begin());
        return m;
    }
    double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
    if (node.translation.size() == 3) std::copy(node.translation.begin(), node.translation.end(), t);
    if (node.rotation.size() == 4) std::copy(node.rotation.begin(), node.rotation.end(), q);
    if (node.scale.size() == 3) std::copy(node.scale.begin(), node.scale.end(), s);
    double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0) for (double& c : q) c /= n;   // glTF readers normalize the quaternion
    double x = q[0], y = q[1], z = q[2], w = q[3];
    Mat4 m{1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
           2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
           2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
           t[0], t[1], t[2], 1};
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) m[c * 4 + r] *= s[c];
    return m;
}

Vec3d transformPoint(const Mat4& m, Vec3d p)
{
    return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
            m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

Vec3d transformVector(const Mat4& m, Vec3d v)
{
    return {m[0] * v.x + m[4] * v.y + m[8] * v.z, m[1] * v.x + m[5] * v.y + m[9] * v.z, m[2] * v.x + m[6] * v.y + m[10] * v.z};
}

// The inverse transpose of the upper 3×3, for normals (column-major), and its determinant.
Mat3 normalMatrix(const Mat4& m, double& det)
{
    double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6], i = m[10];
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    // The cofactor matrix C = det · (M⁻¹)ᵀ, listed row by row transposed, i.e. column by column;
    // divided by the sign of det so that a mirror keeps normals pointing out (length does not
    // matter: normals are normalized after the transform).
    double sign = det < 0 ? -1.0 : 1.0;
    Mat3 cof{e * i - f * h, -(b * i - c * h), b * f - c * e, -(d * i - f * g), a * i - c * g, -(a * f - c * d),
             d * h - e * g, -(a * h - b * g), a * e - b * d};
    // cof[k] holds Cᵀ row-major = C column-major: the element of row r, column c is cof[c * 3 + r].
    for (double& x : cof) x *= sign;
    return cof;
}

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

TextureRef coreTexture(const tinygltf::Model& model, int index, int texCoord, double scale, const tinygltf::ExtensionMap& extensions,
                       const std::string& pointer)
{
    TextureRef ref;
    if (index < 0) return ref;
    if (size_t(index) >= model.textures.size()) {
        throw LoadError(pointer + "/index: " + std::to_string(index) + " is not a texture index (the asset has " +
                        std::to_string(model.textures.size()) + ")");
    }
    ref.texture = index;
    ref.texCoord = texCoord;
    ref.scale = scale;
    auto it = extensions.find("KHR_texture_transform");
    if (it != extensions.end()) {
        tinygltf::Value::Object holder;
        holder["KHR_texture_transform"] = it->second;
        tinygltf::Value::Object info;
        info["extensions"] = tinygltf::Value(holder);
        ref.transform = parseTextureTransform(tinygltf::Value(info), pointer, ref.texCoord);
    }
    return ref;
}

Material convertMaterial(const tinygltf::Model& model, size_t index, std::vector<std::string>& warnings)
{
    const tinygltf::Material& m = model.materials[index];
    std::string p = "/materials/" + std::to_string(index);
    Material out;
    out.name = m.name;
    const auto& pbr = m.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() == 4) std::copy(pbr.baseColorFactor.begin(), pbr.baseColorFactor.end(), out.baseColor);
    out.metallic = pbr.metallicFactor;
    out.roughness = pbr.roughnessFactor;
    out.baseColorTexture = coreTexture(model, pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, 1.0,
                                       pbr.baseColorTexture.extensions, p + "/pbrMetallicRoughness/baseColorTexture");
    out.metallicRoughnessTexture = coreTexture(model, pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, 1.0,
                                               pbr.metallicRoughnessTexture.extensions, p + "/pbrMetallicRoughness/metallicRoughnessTexture");
    out.normalTexture = coreTexture(model, m.normalTexture.index, m.normalTexture.texCoord, m.normalTexture.scale,
                                    m.normalTexture.extensions, p + "/normalTexture");
    out.occlusionTexture = coreTexture(model, m.occlusionTexture.index, m.occlusionTexture.texCoord, m.occlusionTexture.strength,
                                       m.occlusionTexture.extensions, p + "/occlusionTexture");
    out.emissiveTexture = coreTexture(model, m.emissiveTexture.index, m.emissiveTexture.texCoord, 1.0, m.emissiveTexture.extensions,
                                      p + "/emissiveTexture");
    if (m.emissiveFactor.size() == 3) std::copy(m.emissiveFactor.begin(), m.emissiveFactor.end(), out.emissive);
    out.doubleSided = m.doubleSided;
    int textureCount = int(model.textures.size());
    auto strength = m.extensions.find("KHR_materials_emissive_strength");
    if (strength != m.extensions.end() && strength->second.Has("emissiveStrength")) {
        double s = number(strength->second.Get("emissiveStrength"), p + "/extensions/KHR_materials_emissive_strength/emissiveStrength", "≥ 0");
        for (double& e : out.emissive) e *= s;
    }
    out.unlit = m.extensions.count("KHR_materials_unlit") > 0;
    auto ext = m.extensions.find(kExtension);
    if (ext != m.extensions.end()) {
        if (m.extensions.count("KHR_materials_pbrSpecularGlossiness")) {
            throw LoadError(p + "/extensions: " + kExtension + " must not be combined with KHR_materials_pbrSpecularGlossiness (spec, Exclusions)");
        }
        out.extension = parseScratchedAnisotropy(ext->second, p + "/extensions/" + kExtension, textureCount, warnings);
        const TextureRef& s = out.extension->scratch;
        if (s && model.textures[size_t(s.texture)].source < 0) {
            throw LoadError(p + "/extensions/" + kExtension + "/scratchTexture/index: texture " + std::to_string(s.texture) +
                            " has no image source (allowed: a texture with a source image)");
        }
    }
    auto aniso = m.extensions.find("KHR_materials_anisotropy");
    if (aniso != m.extensions.end()) {
        out.anisotropy = parseKhrAnisotropy(aniso->second, p + "/extensions/KHR_materials_anisotropy", textureCount);
    }
    return out;
}

void convertImages(const tinygltf::Model& model, Scene& scene)
{
    for (const tinygltf::Image& img : model.images) {
        Image out;
        out.width = img.width;
        out.height = img.height;
        out.bits = img.bits;
        size_t texels = size_t(std::max(img.width, 0)) * size_t(std::max(img.height, 0));
        bool sixteen = img.bits == 16;
        if (img.component != 4 || img.image.size() != texels * 4 * (sixteen ? 2 : 1)) {
            // only decoded images reach here (decodeImage); anything else has no pixels
            out.width = out.height = 0;
        } else {
            out.rgba.resize(texels * 4);
            double maxCode = sixteen ? 65535.0 : 255.0;
            for (size_t i = 0; i < texels * 4; ++i) {
                uint16_t code;
                if (sixteen) std::memcpy(&code, img.image.data() + 2 * i, 2);
                else code = img.image[i];
                out.rgba[i] = float(code / maxCode);
            }
        }
        scene.images.push_back(std::move(out));
    }
    for (const tinygltf::Texture& t : model.textures) {
        Texture out;
        out.image = t.source >= 0 && size_t(t.source) < model.images.size() ? t.source : -1;
        if (t.sampler >= 0 && size_t(t.sampler) < model.samplers.size()) {
            const tinygltf::Sampler& s = model.samplers[size_t(t.sampler)];
            out.wrapS = s.wrapS;
            out.wrapT = s.wrapT;
        }
        scene.textures.push_back(out);
    }
}

void addPrimitive(const tinygltf::Model& model, size_t meshIndex, size_t primIndex, const Mat4& world, Scene& scene)
{
    const tinygltf::Primitive& prim = model.meshes[meshIndex].primitives[primIndex];
    std::string p = "/meshes/" + std::to_string(meshIndex) + "/primitives/" + std::to_string(primIndex);
    if (prim.mode != TINYGLTF_MODE_TRIANGLES) {
        scene.warnings.push_back(p + "/mode: only triangles are rendered (the extension does not apply to points and lines)");
        return;
    }
    if (prim.material >= 0 && size_t(prim.material) >= model.materials.size()) {
        throw LoadError(p + "/material: " + std::to_string(prim.material) + " is not a material index");
    }
    const Material* material = prim.material >= 0 ? &scene.materials[size_t(prim.material)] : nullptr;
    bool usesExtension = material && material->extension;
    auto attr = [&](const char* name) {
        auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
    };
    if (attr("POSITION") < 0) throw LoadError(p + "/attributes: missing POSITION");
    for (const char* needed : {"NORMAL", "TANGENT"}) {
        if (usesExtension && attr(needed) < 0) {
            throw LoadError(p + "/attributes: missing " + std::string(needed) + " (material " + std::to_string(prim.material) +
                            " uses " + kExtension + ", which needs NORMAL and TANGENT)");
        }
    }
    Mesh mesh;
    mesh.material = prim.material;
    mesh.pointer = p;
    size_t n = 0;
    std::vector<double> pos = readAccessor(model, attr("POSITION"), p + "/attributes/POSITION", 3, n);
    size_t vertexCount = n;
    if (prim.indices >= 0) {
        size_t ic = 0;
        std::vector<double> idx = readAccessor(model, prim.indices, p + "/indices", 1, ic);
        for (size_t i = 0; i + 2 < ic; i += 3) {
            for (size_t k = 0; k < 3; ++k) {
                if (idx[i + k] >= double(vertexCount)) {
                    throw LoadError(p + "/indices: index " + std::to_string(size_t(idx[i + k])) + " is not below the vertex count " +
                                    std::to_string(vertexCount));
                }
                mesh.indices.push_back(uint32_t(idx[i + k]));
            }
        }
    } else {
        for (size_t i = 0; i + 2 < vertexCount; i += 3)
            for (size_t k = 0; k < 3; ++k) mesh.indices.push_back(uint32_t(i + k));
    }
    double det = 0;
    Mat3 nm = normalMatrix(world, det);
    for (size_t v = 0; v < vertexCount; ++v) mesh.positions.push_back(transformPoint(world, {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]}));
    if (attr("NORMAL") >= 0) {
        std::vector<double> nrm = readAccessor(model, attr("NORMAL"), p + "/attributes/NORMAL", 3, n);
        if (n != vertexCount) throw LoadError(p + "/attributes/NORMAL: count differs from POSITION");
        for (size_t v = 0; v < n; ++v) {
            Vec3d a{nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]};
            mesh.normals.push_back(normalize(Vec3d{nm[0] * a.x + nm[3] * a.y + nm[6] * a.z, nm[1] * a.x + nm[4] * a.y + nm[7] * a.z,
                                                   nm[2] * a.x + nm[5] * a.y + nm[8] * a.z}));
        }
    }
    if (attr("TANGENT") >= 0) {
        std::vector<double> tan = readAccessor(model, attr("TANGENT"), p + "/attributes/TANGENT", 4, n);
        if (n != vertexCount) throw LoadError(p + "/attributes/TANGENT: count differs from POSITION");
        // A mirroring transform (det < 0) flips the bitangent that cross(N, T) gives in world
        // space, so the sign w is multiplied by the sign of the determinant.
        double mirror = det < 0 ? -1.0 : 1.0;
        for (size_t v = 0; v < n; ++v) {
            Vec3d t = normalize(transformVector(world, {tan[4 * v], tan[4 * v + 1], tan[4 * v + 2]}));
            mesh.tangents.push_back({t.x, t.y, t.z, (tan[4 * v + 3] < 0 ? -1.0 : 1.0) * mirror});
        }
    }
    for (int set = 0;; ++set) {
        int a = attr(("TEXCOORD_" + std::to_string(set)).c_str());
        if (a < 0) break;
        std::vector<double> uv = readAccessor(model, a, p + "/attributes/TEXCOORD_" + std::to_string(set), 2, n);
        if (n != vertexCount) throw LoadError(p + "/attributes/TEXCOORD_" + std::to_string(set) + ": count differs from POSITION");
        std::vector<std::array<double, 2>> coords(n);
        for (size_t v = 0; v < n; ++v) coords[v] = {uv[2 * v], uv[2 * v + 1]};
        mesh.texcoords.push_back(std::move(coords));
    }
    if (usesExtension && material->extension->scratch) {
        int set = material->extension->scratch.texCoord;
        if (set >= int(mesh.texcoords.size())) {
            throw LoadError(p + "/attributes: missing TEXCOORD_" + std::to_string(set) + " (material " + std::to_string(prim.material) +
                            " reads its scratchTexture from it)");
        }
    }
    if (det < 0) {   // a mirroring node: glTF flips the winding so that front faces stay front
        for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) std::swap(mesh.indices[i + 1], mesh.indices[i + 2]);
    }
    scene.meshes.push_back(std::move(mesh));
}

void visitNode(const tinygltf::Model& model, int index, const Mat4& parent, Scene& scene, std::set<int>& path, int depth)
{
    std::string p = "/nodes/" + std::to_string(index);
    if (index < 0 || size_t(index) >= model.nodes.size()) throw LoadError(p + ": not a node index");
    if (path.count(index)) throw LoadError(p + "/children: the node hierarchy has a cycle");
    if (depth > kMaxNodeDepth) throw LoadError(p + ": nodes nested deeper than " + std::to_string(kMaxNodeDepth));
    path.insert(index);
    const tinygltf::Node& node = model.nodes[size_t(index)];
    Mat4 world = multiply(parent, nodeMatrix(node, p));
    if (node.mesh >= 0) {
        if (size_t(node.mesh) >= model.meshes.size()) throw LoadError(p + "/mesh: not a mesh index");
        for (size_t j = 0; j < model.meshes[size_t(node.mesh)].primitives.size(); ++j) addPrimitive(model, size_t(node.mesh), j, world, scene);
    }
    if (node.camera >= 0) {
        if (size_t(node.camera) >= model.cameras.size()) throw LoadError(p + "/camera: not a camera index");
        const tinygltf::Camera& c = model.cameras[size_t(node.camera)];
        Camera cam;
        cam.node = index;
        cam.world = world;
        cam.orthographic = c.type == "orthographic";
        if (cam.orthographic) {
            cam.xmag = c.orthographic.xmag;
            cam.ymag = c.orthographic.ymag;
            cam.znear = c.orthographic.znear;
            cam.zfar = c.orthographic.zfar;
        } else {
            cam.yfov = c.perspective.yfov;
            cam.aspect = c.perspective.aspectRatio;
            cam.znear = c.perspective.znear;
            cam.zfar = c.perspective.zfar;
        }
        scene.cameras.push_back(cam);
    }
    auto lightExt = node.extensions.find("KHR_lights_punctual");
    if (lightExt != node.extensions.end() && lightExt->second.Has("light")) {
        int li = integer(lightExt->second.Get("light"), p + "/extensions/KHR_lights_punctual/light", 0);
        if (size_t(li) >= model.lights.size()) throw LoadError(p + "/extensions/KHR_lights_punctual/light: not a light index");
        const tinygltf::Light& l = model.lights[size_t(li)];
        Light out;
        std::string lp = "/extensions/KHR_lights_punctual/lights/" + std::to_string(li);
        if (l.type == "directional") out.type = Light::Type::Directional;
        else if (l.type == "spot") out.type = Light::Type::Spot;
        else if (l.type == "point") out.type = Light::Type::Point;
        else throw LoadError(lp + "/type: \"" + l.type + "\" is not one of the allowed values (allowed: \"directional\", \"point\", \"spot\")");
        out.position = transformPoint(world, {0, 0, 0});
        out.direction = normalize(transformVector(world, {0, 0, -1}));
        if (l.color.size() == 3) std::copy(l.color.begin(), l.color.end(), out.color);
        out.intensity = l.intensity;
        out.range = l.range;
        out.innerCone = l.spot.innerConeAngle;
        out.outerCone = l.spot.outerConeAngle;
        scene.lights.push_back(out);
    }
    for (int child : node.children) visitNode(model, child, world, scene, path, depth + 1);
    path.erase(index);
}

}  // namespace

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
