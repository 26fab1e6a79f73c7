#include "renderer.hpp"

#include "burnish/burnish.hpp"
#include "textures.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

namespace burnish::render {

namespace {

constexpr double kPi = 3.141592653589793;
// Smallest cos(inner) − cos(outer) of a spot light: KHR_lights_punctual's sample code keeps the
// cone scale finite when the two angles (nearly) coincide.
constexpr double kMinConeCosineGap = 0.001;
// Roberts' R2 sequence (the plastic number): a 2D low-discrepancy sequence, shifted per ray.
constexpr double kPlastic = 1.324717957244746;
constexpr double kR2a = 1.0 / kPlastic, kR2b = 1.0 / (kPlastic * kPlastic);

uint64_t mix64(uint64_t z)
{
    // SplitMix64 finalizer
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double toUnit(uint64_t bits) { return double(bits >> 11) * (1.0 / 9007199254740992.0); }

double frac(double x) { return x - std::floor(x); }

struct Point {
    Vec3d position;
    Frame<double> frame;
    ShadingInputs<double> inputs;
    Vec3d emissive{};
    double occlusion = 1.0;
    bool unlit = false;
};

const scene::Material kDefaultMaterial{};

std::array<double, 2> uvOf(const std::vector<std::array<double, 2>>& uv, size_t i0, size_t i1, size_t i2, double b0, double b1, double b2)
{
    return {b0 * uv[i0][0] + b1 * uv[i1][0] + b2 * uv[i2][0], b0 * uv[i0][1] + b1 * uv[i1][1] + b2 * uv[i2][1]};
}

std::array<double, 4> fetch(const scene::Scene& scene, const scene::TextureRef& ref, const std::vector<std::array<double, 2>>& uvs, Decode decode)
{
    if (!ref || ref.texCoord < 0 || size_t(ref.texCoord) >= uvs.size()) return {1, 1, 1, 1};
    return sampleTexture(scene, ref.texture, transformUv(ref, uvs[size_t(ref.texCoord)]), decode);
}

// Everything at a hit: attributes, the shading frame (eq. (2)), material inputs, Δ (eq. (18)–(22)).
Point shadingPoint(const scene::Scene& scene, const Geometry& geometry, const Hit& hit, Vec3d origin, Vec3d dir)
{
    const Triangle& tri = geometry.triangles()[hit.triangle];
    const scene::Mesh& mesh = scene.meshes[tri.mesh];
    size_t i0 = mesh.indices[tri.first], i1 = mesh.indices[tri.first + 1], i2 = mesh.indices[tri.first + 2];
    double b1 = hit.b1, b2 = hit.b2, b0 = 1.0 - b1 - b2;
    Point pt;
    pt.position = origin + dir * hit.t;
    Vec3d ng = cross(tri.e1, tri.e2);
    bool front = dot(ng, dir) < 0.0;
    Vec3d n0 = mesh.normals.empty() ? normalize(ng)
                                    : normalize(mesh.normals[i0] * b0 + mesh.normals[i1] * b1 + mesh.normals[i2] * b2);
    Vec3d t0;
    double w = 1.0;
    if (!mesh.tangents.empty()) {
        const auto &a = mesh.tangents[i0], &b = mesh.tangents[i1], &c = mesh.tangents[i2];
        t0 = Vec3d{a[0], a[1], a[2]} * b0 + Vec3d{b[0], b[1], b[2]} * b1 + Vec3d{c[0], c[1], c[2]} * b2;
        w = a[3] * b0 + b[3] * b1 + c[3] * b2 < 0 ? -1.0 : 1.0;
    } else {
        // No TANGENT (only materials without the extension get here, §3.1): any axis ⟂ N.
        t0 = std::fabs(n0.x) < 0.9 ? cross(Vec3d{1, 0, 0}, n0) : cross(Vec3d{0, 1, 0}, n0);
        t0 = cross(n0, t0);
    }
    std::vector<std::array<double, 2>> uvs;
    for (const auto& set : mesh.texcoords) uvs.push_back(uvOf(set, i0, i1, i2, b0, b1, b2));
    const scene::Material& m = mesh.material >= 0 ? scene.materials[size_t(mesh.material)] : kDefaultMaterial;

    Vec3d normalTexel;
    bool hasNormal = false;
    if (m.normalTexture) {
        auto c = fetch(scene, m.normalTexture, uvs, Decode::Linear);
        normalTexel = {m.normalTexture.scale * decodeNormalized(c[0]), m.normalTexture.scale * decodeNormalized(c[1]), decodeNormalized(c[2])};
        hasNormal = true;
    }
    pt.frame = shadingFrame(n0, t0, w, front, hasNormal ? &normalTexel : nullptr);

    ShadingInputs<double>& in = pt.inputs;
    auto base = fetch(scene, m.baseColorTexture, uvs, Decode::Srgb);
    in.baseColor = {m.baseColor[0] * base[0], m.baseColor[1] * base[1], m.baseColor[2] * base[2]};
    double metallic = m.metallic, roughness = m.roughness;
    if (m.metallicRoughnessTexture) {
        auto mr = fetch(scene, m.metallicRoughnessTexture, uvs, Decode::Linear);
        roughness *= mr[1];
        metallic *= mr[2];
    }
    in.metallic = std::clamp(metallic, 0.0, 1.0);
    roughness = std::clamp(roughness, 0.0, 1.0);
    if (m.occlusionTexture) pt.occlusion = 1.0 + m.occlusionTexture.scale * (fetch(scene, m.occlusionTexture, uvs, Decode::Linear)[0] - 1.0);
    auto em = fetch(scene, m.emissiveTexture, uvs, Decode::Srgb);
    pt.emissive = {m.emissive[0] * em[0], m.emissive[1] * em[1], m.emissive[2] * em[2]};
    pt.unlit = m.unlit;

    in.deformation = Deformation::None;
    in.energyConserving = false;
    Distribution distribution = m.extension ? m.extension->distribution : Distribution::GGX;   // core glTF is GGX
    if (m.extension) {
        const scene::ScratchedAnisotropy& ext = *m.extension;
        in.deformation = ext.deformation;
        in.energyConserving = ext.energyConserving;
        if (ext.scratch) {
            auto c = fetch(scene, ext.scratch, uvs, Decode::Linear);
            Vec3d n{decodeNormalized(c[0]), decodeNormalized(c[1]), decodeNormalized(c[2])};
            DeltaTransform<double> tr;
            if (ext.scratch.transform) {
                tr.rotation = ext.scratch.transform->rotation;
                tr.signX = ext.scratch.transform->scaleU < 0 ? -1.0 : 1.0;
                tr.signY = ext.scratch.transform->scaleV < 0 ? -1.0 : 1.0;
            }
            in.delta = scratchDelta(n, ext.scratch.scale, tr);
        }
        if (distribution == Distribution::AshikhminShirley) {
            in.lobe = {distribution, ext.exponents[0], ext.exponents[1]};
            in.theta = ext.rotation;
        } else if (distribution == Distribution::Ward) {
            in.lobe = {distribution, ext.wardRoughness[0], ext.wardRoughness[1]};
            in.theta = ext.rotation;
        }
    }
    if (distribution == Distribution::GGX) {
        // eq. (9) and (10): KHR_materials_anisotropy strength, rotation and direction texture
        double strength = 0.0, rotation = 0.0;
        std::array<double, 3> texel{};
        const std::array<double, 3>* anisotropyTexel = nullptr;
        if (m.anisotropy) {
            strength = m.anisotropy->strength;
            rotation = m.anisotropy->rotation;
            if (m.anisotropy->texture) {
                auto c = fetch(scene, m.anisotropy->texture, uvs, Decode::Linear);
                texel = {c[0], c[1], c[2]};
                anisotropyTexel = &texel;
            }
        }
        GgxParameters<double> ggx = khrAnisotropy(roughness, strength, rotation, anisotropyTexel);
        in.lobe = {Distribution::GGX, ggx.alphaT, ggx.alphaB};
        in.theta = ggx.theta();
    }
    return pt;
}

// Irradiance E (normal to the light) and the unit direction toward it; KHR_lights_punctual.
bool lightAt(const scene::Light& light, Vec3d position, Vec3d& toLight, Vec3d& irradiance)
{
    Vec3d colour{light.color[0] * light.intensity, light.color[1] * light.intensity, light.color[2] * light.intensity};
    if (light.type == scene::Light::Type::Directional) {
        toLight = -light.direction;
        irradiance = colour;
        return true;
    }
    Vec3d offset = light.position - position;
    double d2 = dot(offset, offset);
    if (!(d2 > 0.0)) return false;   // a point on the light itself receives nothing defined
    double d = std::sqrt(d2);
    toLight = offset * (1.0 / d);
    double attenuation = 1.0 / d2;
    if (light.range > 0.0) {
        double r = d / light.range, r4 = r * r * r * r;
        attenuation *= std::clamp(1.0 - r4, 0.0, 1.0);   // the extension's recommended range window
    }
    if (light.type == scene::Light::Type::Spot) {
        double cosOuter = std::cos(light.outerCone);
        double scale = 1.0 / std::max(kMinConeCosineGap, std::cos(light.innerCone) - cosOuter);
        double a = std::clamp(-dot(toLight, light.direction) * scale - cosOuter * scale, 0.0, 1.0);
        attenuation *= a * a;
    }
    irradiance = colour * attenuation;
    return true;
}

Vec3d punctual(const scene::Scene& scene, const Point& pt, Vec3d v)
{
    Vec3d sum{};
    for (const scene::Light& light : scene.lights) {
        Vec3d toLight, e;
        if (!lightAt(light, pt.position, toLight, e)) continue;
        Vec3d l = pt.frame.toLocal(toLight);
        if (!(l.z > 0.0)) continue;
        sum = sum + BRDF_Scratched(l, v, pt.inputs) * e * l.z;   // eq. (17)
    }
    return sum;
}

// ∫ f L_env NoL dω by MIS (power heuristic) of the deformed lobe (spec §3.7, §4.4), the
// environment's texel distribution and, where the point has a diffuse term, cosine sampling.
Vec3d environmentEstimate(const Environment& env, const Point& pt, Vec3d v, int samples, uint64_t seed)
{
    const ShadingInputs<double>& in = pt.inputs;
    bool diffuse = in.metallic < 1.0;
    bool envSampling = env.canSample();
    double shift[3][2];
    for (int s = 0; s < 3; ++s)
        for (int c = 0; c < 2; ++c) shift[s][c] = toUnit(mix64(seed * 6 + uint64_t(s * 2 + c)));
    auto lobePdf = [&](Vec3d l) {
        Vec3d hsum = l + v;
        double len = length(hsum);
        if (!(len > 1e-12)) return 0.0;
        Vec3d h = hsum * (1.0 / len);
        double VoH = dot(v, h);
        if (!(VoH > 0.0)) return 0.0;
        return pdfLight(pdfDeformed(h, in.lobe, in.theta, in.delta, in.deformation), VoH);
    };
    auto cosinePdf = [&](Vec3d l) { return diffuse && l.z > 0.0 ? l.z / kPi : 0.0; };
    auto envPdf = [&](Vec3d lLocal) { return envSampling ? env.pdf(pt.frame.toWorld(lLocal)) : 0.0; };
    Vec3d sum{};
    for (int k = 0; k < samples; ++k) {
        for (int strategy = 0; strategy < 3; ++strategy) {
            double u1 = frac(shift[strategy][0] + k * kR2a), u2 = frac(shift[strategy][1] + k * kR2b);
            Vec3d l;
            double lobeOwn = 0.0;   // the lobe's density at its own sample, from the h it returned (§4.4)
            if (strategy == 0) {
                HalfVectorSample<double> s = sampleDeformed(u1, u2, in.lobe, in.theta, in.delta, in.deformation);
                if (!s.valid) continue;   // a lost sample counts with 0 (spec §3.7)
                double VoH = dot(v, s.h);
                if (!(VoH > 0.0)) continue;
                l = s.h * (2.0 * VoH) - v;
                lobeOwn = pdfLight(s.pdf, VoH);   // eq. (38)
            } else if (strategy == 1) {
                if (!envSampling) continue;
                Vec3d dWorld;
                double p;
                if (!env.sample(u1, u2, dWorld, p)) continue;
                l = pt.frame.toLocal(dWorld);
            } else {
                if (!diffuse) continue;
                double r = std::sqrt(u1), phi = 2.0 * kPi * u2;
                l = {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - u1))};
            }
            if (!(l.z > 0.0)) continue;
            // At the lobe's own sample its density is the sampler's (eq. (37)); elsewhere the
            // preimage of the inverse warp gives it (§3.7, for the MIS weights).
            double pdfs[3] = {strategy == 0 ? lobeOwn : lobePdf(l), envPdf(l), cosinePdf(l)};
            double own = pdfs[strategy];
            if (!(own > 0.0) || !std::isfinite(own)) continue;
            double denom = pdfs[0] * pdfs[0] + pdfs[1] * pdfs[1] + pdfs[2] * pdfs[2];
            double weight = own * own / denom;
            Vec3d f = BRDF_Scratched(l, v, in);
            Vec3d radiance = env.radiance(pt.frame.toWorld(l));
            sum = sum + f * radiance * (l.z * weight / own);
        }
    }
    return sum * (1.0 / samples);
}

}  // namespace

std::vector<float> render(const scene::Scene& scene, const Geometry& geometry, const RenderSettings& s)
{
    std::vector<float> image(size_t(s.width) * size_t(s.height) * 3, 0.0f);
    const scene::Camera& cam = s.camera;
    // camera axes: columns of the node matrix, normalized (scale ignored, as glTF viewers do)
    Vec3d right = normalize(Vec3d{cam.world[0], cam.world[1], cam.world[2]});
    Vec3d up = normalize(Vec3d{cam.world[4], cam.world[5], cam.world[6]});
    Vec3d back = normalize(Vec3d{cam.world[8], cam.world[9], cam.world[10]});
    Vec3d eye{cam.world[12], cam.world[13], cam.world[14]};
    double aspect = double(s.width) / double(s.height);   // the image's aspect, not the camera's
    double tanHalf = std::tan(0.5 * cam.yfov);
    double zfar = cam.zfar > 0.0 ? cam.zfar : std::numeric_limits<double>::infinity();
    int n = std::max(1, s.supersample);
    std::atomic<int> nextRow{0};
    auto worker = [&]() {
        for (int y = nextRow++; y < s.height; y = nextRow++) {
            for (int x = 0; x < s.width; ++x) {
                Vec3d pixel{};
                for (int sj = 0; sj < n; ++sj) {
                    for (int si = 0; si < n; ++si) {
                        double px = x + (si + 0.5) / n, py = y + (sj + 0.5) / n;
                        double ndcX = 2.0 * px / s.width - 1.0, ndcY = 1.0 - 2.0 * py / s.height;
                        Vec3d origin = eye, dir;
                        if (cam.orthographic) {
                            origin = eye + right * (ndcX * cam.ymag * aspect) + up * (ndcY * cam.ymag);
                            dir = -back;
                        } else {
                            dir = right * (ndcX * tanHalf * aspect) + up * (ndcY * tanHalf) - back;   // view depth = t
                        }
                        Hit hit = geometry.intersect(origin, dir, cam.znear, zfar);
                        Vec3d unit = normalize(dir);
                        if (!hit.hit) {
                            pixel = pixel + (s.environment && s.backgroundFromEnvironment ? s.environment->radiance(unit) : s.backgroundColour);
                            continue;
                        }
                        Point pt = shadingPoint(scene, geometry, hit, origin, dir);
                        if (pt.unlit) {
                            pixel = pixel + pt.inputs.baseColor;
                            continue;
                        }
                        Vec3d v = pt.frame.toLocal(-unit);
                        Vec3d value = pt.emissive;
                        if (s.lights) value = value + punctual(scene, pt, v);
                        if (s.environment) {
                            uint64_t seed = mix64(s.seed ^ mix64((uint64_t(y) * uint64_t(s.width) + uint64_t(x)) * 64 + uint64_t(sj * n + si)));
                            value = value + environmentEstimate(*s.environment, pt, v, s.envSamples, seed) * pt.occlusion;
                        }
                        pixel = pixel + value;
                    }
                }
                pixel = pixel * (1.0 / (n * n));
                float* out = &image[(size_t(y) * size_t(s.width) + size_t(x)) * 3];
                out[0] = float(pixel.x);
                out[1] = float(pixel.y);
                out[2] = float(pixel.z);
            }
        }
    };
    int threads = s.threads > 0 ? s.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    return image;
}

}  // namespace burnish::render
