// burnish-cpp-render: renders the conformance cases of a manifest (`burnish conform list --json`)
// with the C++ renderer into OUTDIR/<output.file> (linear RGB float EXR), the images that
// `burnish conform check OUTDIR` judges.
//   burnish conform list --json > manifest.json
//   burnish-cpp-render manifest.json out/cpp [--cases 'fig*'] [--threads 2] [--env-samples 256]
//   burnish conform check out/cpp

#include "bvh.hpp"
#include "environment.hpp"
#include "gltf_loader.hpp"
#include "renderer.hpp"

#include <nlohmann/json.hpp>
#include <tinyexr.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fnmatch.h>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace burnish;

namespace {

constexpr double kDegreesToRadians = 3.141592653589793 / 180.0;
// Monte Carlo samples per sub-pixel ray and MIS strategy unless --env-samples says otherwise:
// 256, i.e. 1024 per pixel at the cases' N = 2, the largest budget of the stored references (128
// to 1024 per pixel, each sample one direction per strategy, like this estimator's). The
// conformance z-test takes the candidate's variance equal to the reference's, so the candidate
// must not be noisier; this estimator is the same three-strategy MIS on a low-discrepancy
// sequence, no noisier per sample. Measured on the studio cases against references at 1024 per
// pixel: 0 to 5 failing pixels per case at 256 (the budget allows 0.5 %, 40 to 60 pixels).
constexpr int kDefaultEnvSamples = 256;

const char* kUsage =
    "usage: burnish-cpp-render MANIFEST OUTDIR [--cases GLOB] [--level LEVEL]... [--threads N] [--env-samples K]\n"
    "  --level, repeatable, is a claim: a case is rendered when every one of its levels is claimed\n"
    "  (conformance/README.md), e.g. --level punctual leaves out [\"punctual\", \"distance\"]\n"
    "  cases whose asset is not glTF (.gltf, .glb; the usd level) are skipped: this renderer reads glTF\n"
    "  burnish conform list --json > manifest.json\n"
    "  burnish-cpp-render manifest.json out/cpp --cases 'fig*'\n"
    "  burnish conform check out/cpp\n";

scene::Mat4 rowMajorToColumnMajor(const json& rows)
{
    scene::Mat4 m{};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m[size_t(c * 4 + r)] = rows.at(size_t(r)).at(size_t(c)).get<double>();
    return m;
}

// The case's camera: the manifest's resolved values where it gives a projection, else the
// asset's camera node that the manifest names.
scene::Camera cameraOf(const json& c, const scene::Scene& sc, const std::string& id)
{
    const json& cam = c.at("camera");
    if (cam.is_number_integer()) {   // a case file's index into the asset's camera nodes
        size_t i = cam.get<size_t>();
        if (i >= sc.cameras.size()) throw std::runtime_error(id + ": /camera: no camera " + std::to_string(i));
        return sc.cameras[i];
    }
    scene::Camera out;
    bool found = false;
    if (cam.contains("gltfNode")) {
        for (const scene::Camera& a : sc.cameras)
            if (a.node == cam["gltfNode"].get<int>()) {
                out = a;
                found = true;
            }
    }
    if (cam.contains("cameraToWorld")) out.world = rowMajorToColumnMajor(cam["cameraToWorld"]);
    std::string type = cam.value("type", found ? (out.orthographic ? "orthographic" : "perspective") : "perspective");
    out.orthographic = type == "orthographic";
    if (cam.contains("yfov")) out.yfov = cam["yfov"].get<double>();
    if (cam.contains("ymag")) out.ymag = cam["ymag"].get<double>();
    if (cam.contains("xmag")) out.xmag = cam["xmag"].get<double>();
    if (cam.contains("znear")) out.znear = cam["znear"].get<double>();
    if (cam.contains("zfar") && cam["zfar"].is_number()) out.zfar = cam["zfar"].get<double>();
    if (!found && !cam.contains("cameraToWorld")) throw std::runtime_error(id + ": /camera: neither gltfNode nor cameraToWorld");
    return out;
}

bool writeExr(const std::string& path, const std::vector<float>& rgb, int width, int height, std::string& error)
{
    const char* err = nullptr;
    // components 3, save_as_fp16 0: 32-bit float R, G, B
    int rc = SaveEXR(rgb.data(), width, height, 3, 0, path.c_str(), &err);
    if (rc != TINYEXR_SUCCESS) {
        error = err ? err : "unknown error";
        if (err) FreeEXRErrorMessage(err);
        return false;
    }
    return true;
}

}  // namespace

int main(int argc, char** argv)
{
    std::string manifestPath, outDir, glob = "*";
    std::set<std::string> claim;
    int threads = 0, envSamplesOverride = 0;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::printf("%s", kUsage);
            return 0;
        }
        if ((a == "--cases" || a == "--level" || a == "--threads" || a == "--env-samples") && i + 1 < argc) {
            std::string v = argv[++i];
            if (a == "--cases") glob = v;
            else if (a == "--level") claim.insert(v);
            else if (a == "--threads") threads = std::stoi(v);
            else envSamplesOverride = std::stoi(v);
        } else if (manifestPath.empty()) {
            manifestPath = a;
        } else if (outDir.empty()) {
            outDir = a;
        } else {
            std::fprintf(stderr, "%s", kUsage);
            return 2;
        }
    }
    if (manifestPath.empty() || outDir.empty()) {
        std::fprintf(stderr, "%s", kUsage);
        return 2;
    }
    json manifest;
    try {
        std::ifstream in(manifestPath);
        if (!in) throw std::runtime_error("cannot open");
        manifest = json::parse(in);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", manifestPath.c_str(), e.what());
        return 2;
    }
    if (manifest.value("format", "") != "burnish-conformance-manifest") {
        std::fprintf(stderr, "%s: /format: not \"burnish-conformance-manifest\"\n", manifestPath.c_str());
        return 2;
    }
    fs::path root = manifest.value("root", fs::path(manifestPath).parent_path().string());
    fs::create_directories(outDir);
    std::map<std::string, std::unique_ptr<render::Environment>> environments;
    int failures = 0, rendered = 0;
    // seconds: wall clock; cpu s: CPU time of every thread (what the case costs on a loaded machine)
    std::printf("%-44s %9s %7s %7s %9s %9s\n", "case", "size", "rays", "env spp", "seconds", "cpu s");
    for (const json& c : manifest.at("cases")) {
        std::string id = c.at("id").get<std::string>();
        if (fnmatch(glob.c_str(), id.c_str(), 0) != 0) continue;
        if (!claim.empty()) {
            // The contract's claim (conformance/README.md, Feature levels): every level of the case
            // claimed, as `burnish conform check --level ...` judges.
            bool judged = true;
            for (const json& l : c.value("levels", json::array())) judged = judged && claim.count(l.get<std::string>()) > 0;
            if (!judged) continue;
        }
        std::string asset = c.at("asset").get<std::string>();
        auto endsWith = [&](const char* suffix) {
            size_t n = std::strlen(suffix);
            return asset.size() >= n && asset.compare(asset.size() - n, n, suffix) == 0;
        };
        if (!endsWith(".gltf") && !endsWith(".glb")) {
            std::printf("%-44s skipped: %s is not glTF (this renderer reads .gltf and .glb)\n", id.c_str(), asset.c_str());
            continue;
        }
        auto start = std::chrono::steady_clock::now();
        std::clock_t cpuStart = std::clock();
        try {
            std::string technique = c.value("technique", "mdf");
            if (technique != "mdf") throw std::runtime_error("technique '" + technique + "' is not rendered (this renderer implements the spec, technique mdf)");
            scene::Scene sc = scene::loadGltf((root / c.at("asset").get<std::string>()).string());
            render::Geometry geometry(sc);
            render::RenderSettings s;
            s.width = c.at("size").at(0).get<int>();
            s.height = c.at("size").at(1).get<int>();
            if (s.width <= 0 || s.height <= 0 || s.width > 8192 || s.height > 8192) throw std::runtime_error("/size: outside 1 … 8192");
            s.supersample = c.value("supersample", 1);
            s.camera = cameraOf(c, sc, id);
            s.lights = c.value("lights", true);
            s.threads = threads;
            if (c.contains("environment") && c["environment"].is_object()) {
                const json& e = c["environment"];
                std::string file = (root / e.at("file").get<std::string>()).string();
                double rotation = e.value("rotationDegrees", 0.0) * kDegreesToRadians;
                double intensity = e.value("intensity", 1.0);
                std::string key = file + "|" + std::to_string(rotation) + "|" + std::to_string(intensity);
                if (!environments.count(key)) environments[key] = std::make_unique<render::Environment>(file, rotation, intensity);
                s.environment = environments[key].get();
            }
            if (c.contains("background") && c["background"].is_array()) {
                s.backgroundFromEnvironment = false;
                s.backgroundColour = {c["background"][0].get<double>(), c["background"][1].get<double>(), c["background"][2].get<double>()};
            }
            s.envSamples = envSamplesOverride > 0 ? envSamplesOverride : kDefaultEnvSamples;
            std::vector<float> image = render::render(sc, geometry, s);
            std::string file = id + ".exr";
            if (c.contains("output")) {
                const json& o = c["output"];
                if (o.is_object() && o.contains("file")) file = o["file"].get<std::string>();
            }
            if (file.find('/') != std::string::npos || file.find("..") != std::string::npos) throw std::runtime_error("/output/file: must be a plain file name");
            std::string error;
            if (!writeExr((fs::path(outDir) / file).string(), image, s.width, s.height, error)) throw std::runtime_error("cannot write " + file + ": " + error);
            double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            double cpu = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
            int rays = s.supersample * s.supersample;
            int envSpp = s.environment ? rays * s.envSamples : 0;   // per pixel and MIS strategy
            std::printf("%-44s %4dx%-4d %7d %7d %9.3f %9.3f\n", id.c_str(), s.width, s.height, rays, envSpp, seconds, cpu);
            std::fflush(stdout);
            ++rendered;
        } catch (const std::exception& e) {
            std::printf("%-44s FAILED: %s\n", id.c_str(), e.what());
            ++failures;
        }
    }
    std::printf("%d rendered, %d failed\n", rendered, failures);
    return failures == 0 && rendered > 0 ? 0 : 1;
}
