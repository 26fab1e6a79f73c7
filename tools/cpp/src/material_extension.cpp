// EXT_materials_scratched_anisotropy, KHR_materials_anisotropy and KHR_texture_transform read
// from tinygltf::Value objects: defaults of spec §2, the closed enums and ranges of the schema
// (spec §7.1), and the warnings of spec §7.2. Integers are read with GetNumberAsDouble and then
// checked to be integral (tinygltf keeps "1.0" as a real and "1" as an int).

#include "gltf_loader.hpp"
#include "material_values.hpp"

#include <tiny_gltf.h>

#include <cmath>
#include <set>
#include <sstream>

namespace burnish::scene {

namespace {

constexpr double kExponentMax = 100000.0;   // spec §2: each exponent in [0, 100000]

const char* kExtensionProperties[] = {"distribution", "exponents", "wardRoughness", "rotation", "deformation",
                                      "energyConserving", "scratchTexture", "extensions", "extras"};

void readPair(const tinygltf::Value& v, const std::string& pointer, double out[2], bool ward)
{
    const char* allowed = ward ? "2 numbers, each 0 < x ≤ 1" : "2 numbers, each 0 … 100000";
    if (!v.IsArray()) {
        throw LoadError(pointer + ": " + describe(v) + " is " + typeName(v) + ", expected an array (allowed: " + allowed + ")");
    }
    if (v.ArrayLen() != 2) {
        throw LoadError(pointer + ": has " + std::to_string(v.ArrayLen()) + " items, expected exactly 2 (allowed: " + allowed + ")");
    }
    for (int i = 0; i < 2; ++i) {
        std::string p = pointer + "/" + std::to_string(i);
        double x = number(v.Get(i), p, ward ? "0 < x ≤ 1" : "0 … 100000");
        if (ward) {
            if (!(x > 0.0)) throw LoadError(p + ": " + formatNumber(x) + " is not above 0 (allowed: 0 < x ≤ 1)");
            if (x > 1.0) throw LoadError(p + ": " + formatNumber(x) + " is above 1 (allowed: 0 < x ≤ 1)");
        } else {
            if (x < 0.0) throw LoadError(p + ": " + formatNumber(x) + " is below 0 (allowed: 0 … 100000)");
            if (x > kExponentMax) throw LoadError(p + ": " + formatNumber(x) + " is above 100000 (allowed: 0 … 100000)");
        }
        out[i] = x;
    }
}

}  // namespace

std::string typeName(const tinygltf::Value& v)
{
    if (v.IsString()) return "a string";
    if (v.IsBool()) return "a boolean";
    if (v.IsArray()) return "an array";
    if (v.IsObject()) return "an object";
    if (v.IsNumber()) return "a number";
    return "null";
}

std::string formatNumber(double x)
{
    if (std::isnan(x)) return "NaN";
    if (std::isinf(x)) return x > 0 ? "Infinity" : "-Infinity";
    if (x == std::floor(x) && std::abs(x) < 1e15) {
        return std::to_string(static_cast<long long>(x));   // integers as written: 200000, not 2e+05
    }
    std::ostringstream s;
    s.precision(17);
    s << x;
    std::string text = s.str();
    // shortest form that reads back: try fewer digits first
    for (int digits = 1; digits <= 17; ++digits) {
        std::ostringstream t;
        t.precision(digits);
        t << x;
        if (std::stod(t.str()) == x) return t.str();
    }
    return text;
}

std::string describe(const tinygltf::Value& v)
{
    if (v.IsString()) return "\"" + v.Get<std::string>() + "\"";
    if (v.IsBool()) return v.Get<bool>() ? "true" : "false";
    if (v.IsNumber()) return formatNumber(v.GetNumberAsDouble());
    if (v.IsArray()) return "[...]";
    if (v.IsObject()) return "{...}";
    return "null";
}

double number(const tinygltf::Value& v, const std::string& pointer, const std::string& allowed)
{
    if (!v.IsNumber()) {
        throw LoadError(pointer + ": " + describe(v) + " is " + typeName(v) + ", expected a number (allowed: " + allowed + ")");
    }
    double x = v.GetNumberAsDouble();
    if (!std::isfinite(x)) {
        throw LoadError(pointer + ": " + formatNumber(x) + " is not a finite number (allowed: finite numbers; JSON has no NaN or Infinity)");
    }
    return x;
}

int integer(const tinygltf::Value& v, const std::string& pointer, int minimum, int maximum)
{
    std::string allowed = maximum == INT32_MAX ? "integers " + std::to_string(minimum) + ", " + std::to_string(minimum + 1) + ", " +
                                                     std::to_string(minimum + 2) + ", …"
                                               : std::to_string(minimum) + " … " + std::to_string(maximum);
    double x = number(v, pointer, allowed);
    if (x != std::floor(x)) {
        throw LoadError(pointer + ": " + formatNumber(x) + " is not an integer (allowed: " + allowed + ")");
    }
    if (x < minimum) {
        throw LoadError(pointer + ": " + formatNumber(x) + " is below " + std::to_string(minimum) + " (allowed: " + allowed + ")");
    }
    if (x > maximum) {
        throw LoadError(pointer + ": " + formatNumber(x) + " is above " + std::to_string(maximum) + " (allowed: " + allowed + ")");
    }
    return int(x);
}

std::optional<TextureTransform> parseTextureTransform(const tinygltf::Value& info, const std::string& pointer, int& texCoord)
{
    if (!info.Has("extensions")) return std::nullopt;
    const tinygltf::Value& ext = info.Get("extensions");
    if (!ext.IsObject() || !ext.Has("KHR_texture_transform")) return std::nullopt;
    const tinygltf::Value& t = ext.Get("KHR_texture_transform");
    std::string p = pointer + "/extensions/KHR_texture_transform";
    if (!t.IsObject()) throw LoadError(p + ": " + describe(t) + " is " + typeName(t) + ", expected an object");
    TextureTransform tr;
    if (t.Has("offset")) {
        const tinygltf::Value& o = t.Get("offset");
        if (!o.IsArray() || o.ArrayLen() != 2) throw LoadError(p + "/offset: expected an array of 2 numbers");
        tr.offsetU = number(o.Get(0), p + "/offset/0", "finite numbers");
        tr.offsetV = number(o.Get(1), p + "/offset/1", "finite numbers");
    }
    if (t.Has("rotation")) tr.rotation = number(t.Get("rotation"), p + "/rotation", "any finite number");
    if (t.Has("scale")) {
        const tinygltf::Value& s = t.Get("scale");
        if (!s.IsArray() || s.ArrayLen() != 2) throw LoadError(p + "/scale: expected an array of 2 numbers");
        tr.scaleU = number(s.Get(0), p + "/scale/0", "finite numbers");
        tr.scaleV = number(s.Get(1), p + "/scale/1", "finite numbers");
    }
    if (t.Has("texCoord")) texCoord = integer(t.Get("texCoord"), p + "/texCoord", 0);
    return tr;
}

TextureRef parseTextureInfo(const tinygltf::Value& info, const std::string& pointer, int textureCount, bool withScale)
{
    if (!info.IsObject()) {
        throw LoadError(pointer + ": " + describe(info) + " is " + typeName(info) + ", expected an object (allowed: a normalTextureInfo)");
    }
    if (!info.Has("index")) throw LoadError(pointer + ": missing required property \"index\"");
    TextureRef ref;
    ref.texture = integer(info.Get("index"), pointer + "/index", 0);
    if (textureCount >= 0 && ref.texture >= textureCount) {
        throw LoadError(pointer + "/index: " + std::to_string(ref.texture) + " is not a texture index (the asset has " +
                        std::to_string(textureCount) + " texture" + (textureCount == 1 ? "" : "s") + "; allowed: " +
                        (textureCount == 0 ? std::string("none") : "0 … " + std::to_string(textureCount - 1)) + ")");
    }
    if (info.Has("texCoord")) ref.texCoord = integer(info.Get("texCoord"), pointer + "/texCoord", 0);
    if (withScale && info.Has("scale")) ref.scale = number(info.Get("scale"), pointer + "/scale", "any finite number");
    ref.transform = parseTextureTransform(info, pointer, ref.texCoord);
    return ref;
}

ScratchedAnisotropy parseScratchedAnisotropy(const tinygltf::Value& object, const std::string& pointer, int textureCount,
                                             std::vector<std::string>& warnings)
{
    if (!object.IsObject()) {
        throw LoadError(pointer + ": " + describe(object) + " is " + typeName(object) + ", expected an object");
    }
    ScratchedAnisotropy ext;
    std::string distributionName = "ashikhmin-shirley";
    if (object.Has("distribution")) {
        const tinygltf::Value& d = object.Get("distribution");
        std::string s = d.IsString() ? d.Get<std::string>() : "";
        if (!d.IsString() || (s != "ashikhmin-shirley" && s != "ward" && s != "ggx")) {
            throw LoadError(pointer + "/distribution: " + describe(d) +
                            " is not one of the allowed values (allowed: \"ashikhmin-shirley\", \"ward\", \"ggx\")");
        }
        distributionName = s;
        ext.distribution = s == "ward" ? Distribution::Ward : s == "ggx" ? Distribution::GGX : Distribution::AshikhminShirley;
    }
    if (object.Has("exponents")) readPair(object.Get("exponents"), pointer + "/exponents", ext.exponents, false);
    if (object.Has("wardRoughness")) readPair(object.Get("wardRoughness"), pointer + "/wardRoughness", ext.wardRoughness, true);
    if (object.Has("rotation")) ext.rotation = number(object.Get("rotation"), pointer + "/rotation", "any finite number");
    if (object.Has("deformation")) {
        const tinygltf::Value& d = object.Get("deformation");
        std::string s = d.IsString() ? d.Get<std::string>() : "";
        if (!d.IsString() || (s != "none" && s != "linear" && s != "smooth")) {
            throw LoadError(pointer + "/deformation: " + describe(d) +
                            " is not one of the allowed values (allowed: \"none\", \"linear\", \"smooth\")");
        }
        ext.deformation = s == "none" ? Deformation::None : s == "linear" ? Deformation::Linear : Deformation::Smooth;
    }
    if (object.Has("energyConserving")) {
        const tinygltf::Value& e = object.Get("energyConserving");
        if (!e.IsBool()) {
            throw LoadError(pointer + "/energyConserving: " + describe(e) + " is " + typeName(e) +
                            ", expected a boolean (allowed: true, false)");
        }
        ext.energyConserving = e.Get<bool>();
    }
    if (object.Has("scratchTexture")) {
        ext.scratch = parseTextureInfo(object.Get("scratchTexture"), pointer + "/scratchTexture", textureCount, true);
    }
    // Warnings of spec §7.2.
    if (object.Has("wardRoughness") && ext.distribution != Distribution::Ward) {
        warnings.push_back(pointer + "/wardRoughness: warning: wardRoughness is ignored with distribution \"" + distributionName +
                           "\" (it applies to \"ward\" only)");
    }
    if (object.Has("exponents") && ext.distribution != Distribution::AshikhminShirley) {
        warnings.push_back(pointer + "/exponents: warning: exponents is ignored with distribution \"" + distributionName +
                           "\" (it applies to \"ashikhmin-shirley\" only)");
    }
    if (ext.distribution == Distribution::GGX && ext.rotation != 0.0) {
        warnings.push_back(pointer + "/rotation: warning: rotation is ignored with distribution \"ggx\" (ggx takes its rotation "
                           "from KHR_materials_anisotropy anisotropyRotation)");
    }
    std::set<std::string> known(std::begin(kExtensionProperties), std::end(kExtensionProperties));
    for (const std::string& key : object.Keys()) {
        if (!known.count(key)) {
            warnings.push_back(pointer + "/" + key + ": warning: unknown property \"" + key +
                               "\" is ignored (allowed: distribution, exponents, wardRoughness, rotation, deformation, "
                               "energyConserving, scratchTexture, extensions, extras)");
        }
    }
    return ext;
}

KhrAnisotropy parseKhrAnisotropy(const tinygltf::Value& object, const std::string& pointer, int textureCount)
{
    if (!object.IsObject()) throw LoadError(pointer + ": expected an object");
    KhrAnisotropy a;
    if (object.Has("anisotropyStrength")) {
        a.strength = number(object.Get("anisotropyStrength"), pointer + "/anisotropyStrength", "0 … 1");
        if (a.strength < 0.0 || a.strength > 1.0) {
            throw LoadError(pointer + "/anisotropyStrength: " + formatNumber(a.strength) + " is outside 0 … 1 (allowed: 0 … 1)");
        }
    }
    if (object.Has("anisotropyRotation")) a.rotation = number(object.Get("anisotropyRotation"), pointer + "/anisotropyRotation", "any finite number");
    if (object.Has("anisotropyTexture")) {
        a.texture = parseTextureInfo(object.Get("anisotropyTexture"), pointer + "/anisotropyTexture", textureCount, false);
    }
    return a;
}

}  // namespace burnish::scene
