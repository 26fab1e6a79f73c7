// glTF loading, the model's materials, images and textures: the core material with
// KHR_texture_transform, KHR_materials_emissive_strength, KHR_materials_unlit,
// KHR_materials_anisotropy and the extension (spec §3, §7.2; the extension object's own parser
// is material_extension.cpp).

#include "gltf_internal.hpp"
#include "material_values.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>

namespace burnish::scene {

namespace {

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

}  // namespace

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

}  // namespace burnish::scene
