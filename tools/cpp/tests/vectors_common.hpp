// Shared by the vector test's files (test_vectors.cpp: main and the file's tolerance;
// vectors_brdf.cpp: texels, warps, brdf; vectors_frames.cpp: frames, uvTransforms;
// vectors_lookups.cpp: images, sampling, the lookups, ggxParameters, thresholds): the JSON
// readers, the float rounding, the comparison helpers and the result table.
#pragma once

#include "burnish/burnish.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace vectors {

using json = nlohmann::json;
using namespace burnish;

constexpr double kFileRtolDefault = 1e-12;      // conformance/testvectors.py CURRENT_RTOL
constexpr double kDoubleRounding = 1e-15;       // δp in float64: a few ulps of a unit vector (normalize, unwarp)
constexpr double kFloatBase = 1e-5;             // spec §6.3: every D within 1e-5 relative
constexpr double kFloatUnwarp = 5e-7;           // spec §6.3: unwarps within 5e-7 (float32)
constexpr double kFloatUnwarpAtClamp = 2e-6;    // spec §6.3: the bound measured at the clamp
constexpr double kFloatEpsilon = 5.96e-8;      // 2^-24, float32 unit roundoff
constexpr double kPeakShare = 1e-3;             // spec §6.3: judged where D > 1e-3 of its peak
constexpr double kFdStep = 1e-7;                // finite-difference step of the conditioning

inline std::string g_detail;   // extra context printed with a failure
inline double g_atol = 0.0;    // the file's float64 absolute tolerance (format 2), 0 otherwise
// The largest raw relative error |got − want| / max(|got|, |want|) (the file's atol not
// subtracted) that relErr and relErrVec computed since the last Worst::note: the table shows it,
// while the judgement uses the file's rule, which forgives differences up to atol.
inline double g_raw = 0.0;

struct Worst {
    double error = 0.0;
    int failures = 0, checked = 0, skipped = 0;
    std::string where;
    void note(double e, double tol, const std::string& id)
    {
        ++checked;
        double shown = std::max(e, g_raw);
        g_raw = 0.0;
        if (shown > error || std::isnan(e)) {
            error = std::isnan(e) ? e : shown;
            where = id;
        }
        if (!(e <= tol)) {
            ++failures;
            if (failures <= 5) {
                std::printf("  FAIL %s: error %.3g > tolerance %.3g%s\n", id.c_str(), e, tol, g_detail.c_str());
            }
        }
    }
    // A case judged by ratio = |error| / allowed ≤ 1 where the allowed error is absolute (lookup
    // latitudes, ulps), while the table shows its relative error `shown`.
    void judge(double shown, double ratio, const std::string& id)
    {
        ++checked;
        g_raw = 0.0;
        if (shown > error || std::isnan(shown)) {
            error = shown;
            where = id;
        }
        if (!(ratio <= 1.0)) {
            ++failures;
            if (failures <= 5) {
                std::printf("  FAIL %s: error %.3g of the allowed%s\n", id.c_str(), ratio, g_detail.c_str());
            }
        }
    }
};

inline std::map<std::string, Worst> g_table;
   // "category precision" -> worst

inline Vec2<double> v2(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }
inline Vec3<double> v3(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

template <typename T> Vec2<T> as(Vec2<double> a) { return Vec2<T>{T(a.x), T(a.y)}; }
template <typename T> Vec3<T> as(Vec3<double> a) { return Vec3<T>{T(a.x), T(a.y), T(a.z)}; }
inline Vec2<double> roundF(Vec2<double> a) { return Vec2<double>(as<float>(a)); }
inline Vec3<double> roundF(Vec3<double> a) { return Vec3<double>(as<float>(a)); }

// |got − want| / max(|want|, |got|), less the file's absolute tolerance (format 2: "|stored −
// computed| ≤ rtol · max(|stored|, |computed|) + atol"); the float checks have g_atol = 0 effect
// only through values far below their judged range.
inline double relErr(double got, double want)
{
    if (got == want) {
        return 0.0;
    }
    double scale = std::max({std::abs(want), std::abs(got), 1e-300});
    g_raw = std::max(g_raw, std::abs(got - want) / scale);
    return std::max(std::abs(got - want) - g_atol, 0.0) / scale;
}

inline Deformation parseMode(const std::string& s)
{
    if (s == "none") return Deformation::None;
    if (s == "linear") return Deformation::Linear;
    if (s == "smooth") return Deformation::Smooth;
    if (s == "smooth-exact") return Deformation::SmoothExact;
    throw std::runtime_error("unknown deformation '" + s + "'");
}

inline Distribution parseDistribution(const std::string& s)
{
    if (s == "ashikhmin-shirley") return Distribution::AshikhminShirley;
    if (s == "ward") return Distribution::Ward;
    if (s == "ggx") return Distribution::GGX;
    throw std::runtime_error("unknown distribution '" + s + "'");
}

// |∇_{p'} log Q| of a function of the unit half vector, by central differences in double.
template <typename F>
double logGradient(Vec3<double> h, F q)
{
    double q0 = q(h);
    if (!(q0 > 0.0)) {
        return 0.0;
    }
    double step = std::min(kFdStep, 0.25 * h.z * h.z);
    auto at = [&](double dx, double dy) {
        Vec3<double> g{h.x + dx, h.y + dy, 0.0};
        double z2 = 1.0 - g.x * g.x - g.y * g.y;
        if (z2 <= 0.0) return q0;
        g.z = std::sqrt(z2);
        double v = q(g);
        return v > 0.0 ? v : q0;
    };
    double gx = (std::log(at(step, 0)) - std::log(at(-step, 0))) / (2 * step);
    double gy = (std::log(at(0, step)) - std::log(at(0, -step))) / (2 * step);
    return std::sqrt(gx * gx + gy * gy);
}

// The sections (each adds its rows to g_table).
void runTexels(const json& cases, double rtol);
void runWarps(const json& cases, double rtol);
void runBrdf(const json& cases, double rtol);
void runFrames(const json& cases, double rtol);
void runUvTransforms(const json& cases, double rtol);
void runImages(const json& images);
void runSampling(const json& cases, double rtol);
void runScratchLookups(const json& cases, double rtol);
void runGgxParameters(const json& cases, double rtol);
void runAnisotropyLookups(const json& cases, double rtol);
void runThresholds(const json& cases, double rtol);
void runUvTransformsFloat(const json& cases);

}  // namespace vectors
