// The C++ CPU renderer of conformance cases: N × N rays per pixel at the stratum centres, per
// hit emission + punctual lights (no shadows) + occlusion × the environment's Monte Carlo
// estimate; a missed ray sees the background (the environment, exact, or a colour).
// Shading uses the header-only library (include/burnish) in double precision.
#pragma once

#include "bvh.hpp"
#include "environment.hpp"
#include "scene.hpp"

#include <optional>
#include <string>
#include <vector>

namespace burnish::render {

struct RenderSettings {
    int width = 0, height = 0;
    int supersample = 1;                // N: N × N sub-pixel rays at ((i + ½)/N, (j + ½)/N)
    scene::Camera camera;
    bool lights = true;
    const Environment* environment = nullptr;
    bool backgroundFromEnvironment = true;
    Vec3d backgroundColour{};
    int envSamples = 256;               // Monte Carlo samples per sub-pixel ray and strategy
    uint64_t seed = 20261213;
    int threads = 0;                    // 0: std::thread::hardware_concurrency()
};

// Linear radiance, RGB, row 0 at the top (width · height · 3 floats).
std::vector<float> render(const scene::Scene& scene, const Geometry& geometry, const RenderSettings& settings);

}  // namespace burnish::render
