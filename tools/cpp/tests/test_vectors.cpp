// Runs every case of conformance/vectors/brdf.json through the C++ library, in double and in
// float, and prints the worst relative error per category.
//
// double: the library against the file's float64 values, within the file's float64 tolerance
//   (its stored "tolerance" when the file has one, else the 1e-12 relative of
//   conformance/testvectors.py CURRENT_RTOL) plus the conditioning of the quantity at float64
//   rounding: a last-bit difference of h moves log D by |∇ log D| · 1e-16, which for e = 1e5
//   exceeds 1e-12 by itself.
// float: spec §6.3 holds a float32 implementation to "the same float32-representable inputs".
//   The inputs are rounded to float, the double library is evaluated at the rounded inputs (the
//   double run above ties it to the file), and the float result must lie within §6.3's bounds of
//   it: D within 1e-5 + |∇ log D| δp relative where D > 1e-3 of the lobe's peak, δp = 5e-7 (the
//   float32 unwarp bound), the unwarps within 5e-7 absolute (2e-6 at the clamp |Δ| = 0.99, the
//   bound §6.3 measured there), and the hard cases of §4.6 exactly (f = 0 where the model's f
//   is 0). The same bound is applied to f (its F and V terms add float rounding only).
// Cone-point cases (flag conePoint, §6.2) are compared like every other case, against §3.5's
// rule (the factor's direction mean within r_cone = 1e-5 of C'). The cases the file marks "skip"
// (the flagged smooth brdf cases next to the rim, where the 1/h_z factor magnifies input rounding
// beyond any useful bound) are compared in double and skipped in float only.
// Format 2's lookup sections (conformance/vectors/README.md): `images` is read first and checked
// (codes within their bits, sizes consistent); `sampling`, `scratchLookups`, `anisotropyLookups`
// run burnish/lookup.hpp (the renderer's own texture path) in double against the file, and in
// float at the float-rounded inputs against the double result there, within spec §6.5's
// filtering precision (2^-8 of the footprint's range + 2^-16) carried through eq. (18)–(22) or
// eq. (10), plus 2e-6 for float ulps of unit results; `thresholds` in float must land on the
// file's side of each threshold and within 2e-6 of its Δ. The table's "worst err" is relative
// (|got − want| / max(|got|, |want|)) in every row; rows judged by an absolute bound say so above.
// Unknown sections (a later format) are counted and reported, not failed.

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

using json = nlohmann::json;
using namespace burnish;

namespace {

constexpr double kFileRtolDefault = 1e-12;      // conformance/testvectors.py CURRENT_RTOL
constexpr double kDoubleRounding = 1e-15;       // δp in float64: a few ulps of a unit vector (normalize, unwarp)
constexpr double kFloatBase = 1e-5;             // spec §6.3: every D within 1e-5 relative
constexpr double kFloatUnwarp = 5e-7;           // spec §6.3: unwarps within 5e-7 (float32)
constexpr double kFloatUnwarpAtClamp = 2e-6;    // spec §6.3: the bound measured at the clamp
constexpr double kFloatEpsilon = 5.96e-8;      // 2^-24, float32 unit roundoff
constexpr double kPeakShare = 1e-3;             // spec §6.3: judged where D > 1e-3 of its peak
constexpr double kFdStep = 1e-7;                // finite-difference step of the conditioning

std::string g_detail;   // extra context printed with a failure
double g_atol = 0.0;    // the file's float64 absolute tolerance (format 2), 0 otherwise
// The largest raw relative error |got − want| / max(|got|, |want|) (the file's atol not
// subtracted) that relErr and relErrVec computed since the last Worst::note: the table shows it,
// while the judgement uses the file's rule, which forgives differences up to atol.
double g_raw = 0.0;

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

std::map<std::string, Worst> g_table;
   // "category precision" -> worst

Vec2<double> v2(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }
Vec3<double> v3(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

template <typename T> Vec2<T> as(Vec2<double> a) { return Vec2<T>{T(a.x), T(a.y)}; }
template <typename T> Vec3<T> as(Vec3<double> a) { return Vec3<T>{T(a.x), T(a.y), T(a.z)}; }
Vec2<double> roundF(Vec2<double> a) { return Vec2<double>(as<float>(a)); }
Vec3<double> roundF(Vec3<double> a) { return Vec3<double>(as<float>(a)); }

// |got − want| / max(|want|, |got|), less the file's absolute tolerance (format 2: "|stored −
// computed| ≤ rtol · max(|stored|, |computed|) + atol"); the float checks have g_atol = 0 effect
// only through values far below their judged range.
double relErr(double got, double want)
{
    if (got == want) {
        return 0.0;
    }
    double scale = std::max({std::abs(want), std::abs(got), 1e-300});
    g_raw = std::max(g_raw, std::abs(got - want) / scale);
    return std::max(std::abs(got - want) - g_atol, 0.0) / scale;
}

Deformation parseMode(const std::string& s)
{
    if (s == "none") return Deformation::None;
    if (s == "linear") return Deformation::Linear;
    if (s == "smooth") return Deformation::Smooth;
    if (s == "smooth-exact") return Deformation::SmoothExact;
    throw std::runtime_error("unknown deformation '" + s + "'");
}

Distribution parseDistribution(const std::string& s)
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

double fileRtol(const json& doc)
{
    if (doc.contains("tolerance") && doc["tolerance"].is_object() && doc["tolerance"].contains("float64") &&
        doc["tolerance"]["float64"].is_object() && doc["tolerance"]["float64"].contains("atol") &&
        doc["tolerance"]["float64"]["atol"].is_number()) {
        g_atol = doc["tolerance"]["float64"]["atol"].get<double>();
    }
    // format 2 stores its tolerance; accept a number or an object naming the float64 one.
    if (doc.contains("tolerance")) {
        const json& t = doc["tolerance"];
        if (t.is_number()) return t.get<double>();
        for (const char* key : {"float64", "double", "rtol", "relative"}) {
            if (t.is_object() && t.contains(key)) {
                const json& v = t[key];
                if (v.is_number()) return v.get<double>();
                if (v.is_object() && v.contains("rtol") && v["rtol"].is_number()) return v["rtol"].get<double>();
                if (v.is_object() && v.contains("relative") && v["relative"].is_number()) return v["relative"].get<double>();
            }
        }
    }
    return kFileRtolDefault;
}

// ---------------------------------------------------------------- texels, eq. (18)–(22)

template <typename T>
Vec2<T> texelDelta(const json& c)
{
    int bits = c.at("bits").get<int>();
    const json& s = c.at("texel");
    Vec3<T> n{decodeChannel(T(s.at(0).get<double>()), bits), decodeChannel(T(s.at(1).get<double>()), bits),
              decodeChannel(T(s.at(2).get<double>()), bits)};
    DeltaTransform<T> tr{T(c.at("rotation").get<double>()), T(c.at("scaleSign").at(0).get<double>()),
                         T(c.at("scaleSign").at(1).get<double>())};
    return scratchDelta(n, T(c.at("scale").get<double>()), tr);
}

void runTexels(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "texels/" + std::to_string(i);
        Vec2<double> want = v2(c.at("delta"));
        Vec2<double> gotD = texelDelta<double>(c);
        double scale = std::max(length(want), 1e-300);
        g_table["texels double"].note(length(gotD - want) / scale, rtol, id);
        // float: stored codes are exact in float; rotation and scale are rounded, so compare
        // with the double library at the same rounded inputs, |Δ| error ≤ 1e-6 (a few float ulps
        // of a unit vector through normalize, rotate and clamp).
        json cf = c;
        cf["scale"] = double(float(c.at("scale").get<double>()));
        cf["rotation"] = double(float(c.at("rotation").get<double>()));
        Vec2<double> wantF = texelDelta<double>(cf);
        Vec2<double> gotF(texelDelta<float>(cf));
        g_table["texels float"].note(length(gotF - wantF), 1e-6, id);
    }
}

// ---------------------------------------------------------------- warps, eq. (26)–(31)

void runWarps(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "warps/" + std::to_string(i) + " (" + c.at("mode").get<std::string>() + ")";
        Deformation mode = parseMode(c.at("mode").get<std::string>());
        Vec3<double> h = v3(c.at("h"));
        Vec2<double> delta = v2(c.at("delta"));
        Vec2<double> p = unwarp(h, delta, mode);
        Vec2<double> wantP = v2(c.at("p"));
        g_table["warps.p double"].note(length(p - wantP), rtol, id);
        double factor = energyFactor(h, p, delta, mode);
        double wantFactor = c.at("energyFactor").get<double>();
        // Cone points (flag conePoint) are compared like every other case (§6.2): the factor there
        // is the direction mean of §3.5's rule, and the conditioning inside r_cone is 0.
        auto factorOf = [&](Vec3<double> g) { return energyFactor(g, unwarp(g, delta, mode), delta, mode); };
        double cond = logGradient(h, factorOf) * kDoubleRounding;
        g_table["warps.energyFactor double"].note(relErr(factor, wantFactor), rtol + cond, id);
        // float
        Vec3<double> hr = roundF(h);
        Vec2<double> dr = roundF(delta);
        Vec3<float> hf = as<float>(hr);
        Vec2<float> df = as<float>(dr);
        Vec2<double> pRef = unwarp(hr, dr, mode);
        Vec2<double> pF(unwarp(hf, df, mode));
        double unwarpBound = length(dr) > 0.9 ? kFloatUnwarpAtClamp : kFloatUnwarp;
        g_table["warps.p float"].note(length(pF - pRef), unwarpBound, id);
        {
            double ref = energyFactor(hr, pRef, dr, mode);
            double got = energyFactor(hf, unwarp(hf, df, mode), df, mode);
            double cond = logGradient(hr, factorOf) * unwarpBound;
            g_table["warps.energyFactor float"].note(relErr(got, ref), kFloatBase + cond, id);
        }
    }
}

// ---------------------------------------------------------------- brdf, eq. (12)–(17)

struct BrdfCase {
    ShadingInputs<double> in;
    Vec3<double> l, v;
};

template <typename T, typename U>
ShadingInputs<T> cast(const ShadingInputs<U>& d)
{
    ShadingInputs<T> s;
    s.lobe = {d.lobe.distribution, T(d.lobe.a), T(d.lobe.b)};
    s.theta = T(d.theta);
    s.deformation = d.deformation;
    s.energyConserving = d.energyConserving;
    s.delta = Vec2<T>(d.delta);
    s.baseColor = Vec3<T>(d.baseColor);
    s.metallic = T(d.metallic);
    return s;
}

// D' at h = normalize(l + v), or (0, 0, 1) when |l + v| ≤ 1e-6 (spec §6.2, brdf section).
template <typename T>
T deformedOf(Vec3<T> l, Vec3<T> v, const ShadingInputs<T>& in)
{
    Vec3<T> sum = l + v;
    T len = length(sum);
    Vec3<T> h = len > T(1e-6) ? sum * (T(1) / len) : Vec3<T>{T(0), T(0), T(1)};
    return D_Deformed(h, in.delta, in.theta, in.lobe, in.deformation, in.energyConserving);
}

double lobePeak(const Lobe<double>& lobe)
{
    return D_Material(Vec2<double>{0.0, 0.0}, lobe);
}

void runBrdf(const json& cases, double rtol)
{
    // group = material × mode × flag, contiguous in the file; groupIndex is the case's index in it.
    std::map<std::string, double> groupMaxF;
    std::vector<BrdfCase> parsed;
    std::vector<std::string> keys;
    std::vector<int> indexInGroup;
    std::map<std::string, int> counter;
    for (const json& c : cases) {
        BrdfCase b;
        b.in.lobe.distribution = parseDistribution(c.at("distribution").get<std::string>());
        b.in.lobe.a = c.at("params").at(0).get<double>();
        b.in.lobe.b = c.at("params").at(1).get<double>();
        b.in.theta = c.at("rotation").get<double>();
        b.in.deformation = parseMode(c.at("deformation").get<std::string>());
        b.in.energyConserving = c.at("energyConserving").get<bool>();
        b.in.delta = v2(c.at("delta"));
        b.in.baseColor = v3(c.at("baseColor"));
        b.in.metallic = c.at("metallic").get<double>();
        b.l = v3(c.at("l"));
        b.v = v3(c.at("v"));
        std::string key = c.at("distribution").get<std::string>() + " " + c.at("params").dump() + " " +
                          c.at("deformation").get<std::string>() + (b.in.energyConserving ? " ec" : "");
        const json& f = c.at("f");
        double fmax = std::max({std::abs(f.at(0).get<double>()), std::abs(f.at(1).get<double>()),
                                std::abs(f.at(2).get<double>())});
        groupMaxF[key] = std::max(groupMaxF[key], fmax);
        indexInGroup.push_back(counter[key]++);
        keys.push_back(key);
        parsed.push_back(b);
    }
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        const BrdfCase& b = parsed[i];
        std::string id = "brdf/" + std::to_string(i) + " [" + keys[i] + " #" + std::to_string(indexInGroup[i]) + "]";
        // "skip" (§6.2): a float32 consumer need not compare it; the float64 value is exact.
        bool skipFloat = c.contains("skip");
        const char* cat = b.in.lobe.distribution == Distribution::AshikhminShirley ? "brdf.AS"
                        : b.in.lobe.distribution == Distribution::Ward ? "brdf.Ward" : "brdf.GGX";
        std::string catD = std::string(cat) + ".D", catF = std::string(cat) + ".f";
        double wantD = c.at("D").get<double>();
        Vec3<double> wantF = v3(c.at("f"));
        double peak = lobePeak(b.in.lobe);
        double fFloor = kPeakShare * groupMaxF[keys[i]];
        // double
        auto dOfH = [&](const ShadingInputs<double>& in) {
            return [&in](Vec3<double> h) { return D_Deformed(h, in.delta, in.theta, in.lobe, in.deformation, in.energyConserving); };
        };
        Vec3<double> sum = b.l + b.v;
        Vec3<double> h = length(sum) > 1e-6 ? normalize(sum) : Vec3<double>{0, 0, 1};
        double gradD = logGradient(h, dOfH(b.in));
        double gotD = deformedOf(b.l, b.v, b.in);
        g_table[catD + " double"].note(relErr(gotD, wantD), rtol + gradD * kDoubleRounding, id);
        Vec3<double> gotF = BRDF_Scratched(b.l, b.v, b.in);
        double ef = std::max({relErr(gotF.x, wantF.x), relErr(gotF.y, wantF.y), relErr(gotF.z, wantF.z)});
        g_table[catF + " double"].note(ef, rtol + gradD * kDoubleRounding, id);
        if (skipFloat) {
            ++g_table[catD + " float"].skipped;
            ++g_table[catF + " float"].skipped;
            continue;
        }
        // float, at the rounded inputs
        BrdfCase r = b;
        r.l = roundF(b.l);
        r.v = roundF(b.v);
        r.in = cast<double>(cast<float>(b.in));
        ShadingInputs<float> inF = cast<float>(b.in);
        Vec3<float> lf = as<float>(r.l), vf = as<float>(r.v);
        double refD = deformedOf(r.l, r.v, r.in);
        double gotDF = deformedOf(lf, vf, inF);
        Vec3<double> sumR = r.l + r.v;
        Vec3<double> hR = length(sumR) > 1e-6 ? normalize(sumR) : Vec3<double>{0, 0, 1};
        // δp: the unwarp bound of §6.3 plus the float rounding of l + v, which normalize() turns
        // into an error of h of ε (|l| + |v|) / |l + v| (grazing and near-opposite directions).
        double unwarpBound = length(r.in.delta) > 0.9 ? kFloatUnwarpAtClamp : kFloatUnwarp;
        double sumLen = std::max(length(sumR), 1e-6);
        double deltaP = unwarpBound + kFloatEpsilon * 2.0 / sumLen;
        double tolF = kFloatBase + logGradient(hR, dOfH(r.in)) * deltaP;
        char buf[160];
        std::snprintf(buf, sizeof buf, " (|l+v| %.3g, |grad log D| %.3g, |delta| %.3g, h.z %.3g, D %.3g)", sumLen,
                      logGradient(hR, dOfH(r.in)), length(r.in.delta), hR.z, refD);
        g_detail = buf;
        if (refD > kPeakShare * peak) {
            g_table[catD + " float"].note(relErr(gotDF, refD), tolF, id);
        } else {
            ++g_table[catD + " float"].skipped;
        }
        Vec3<double> refF = BRDF_Scratched(r.l, r.v, r.in);
        Vec3<double> gotFF(BRDF_Scratched(lf, vf, inF));
        bool modelZero = wantF.x == 0.0 && wantF.y == 0.0 && wantF.z == 0.0;
        if (modelZero) {   // §4.6 hard cases: f exactly 0 where the model's f is 0
            g_table[catF + " float"].note(gotFF.x == 0.0 && gotFF.y == 0.0 && gotFF.z == 0.0 ? 0.0 : 1.0, 0.0, id);
        } else if (std::max({refF.x, refF.y, refF.z}) > fFloor) {
            double e = std::max({relErr(gotFF.x, refF.x), relErr(gotFF.y, refF.y), relErr(gotFF.z, refF.z)});
            g_table[catF + " float"].note(e, tolF, id);
        } else {
            ++g_table[catF + " float"].skipped;
        }
        if (!isFinite(gotFF) || !std::isfinite(gotDF)) {
            g_table[catF + " float"].note(1.0, 0.0, id + " (not finite)");
        }
    }
}

// ---------------------------------------------------------------- format 2: frames, uvTransforms, ggxParameters

void runFrames(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "frames/" + std::to_string(i);
        Vec3<double> n = v3(c.at("normal")), t = v3(c.at("tangent"));
        double w = c.at("tangentW").get<double>();
        bool front = c.at("frontFacing").get<bool>();
        Vec3<double> texel;
        bool hasTexel = !c.at("normalTexel").is_null();
        if (hasTexel) {
            int bits = c.value("normalBits", 8);
            double scale = c.value("normalScale", 1.0);
            const json& s = c["normalTexel"];
            texel = {scale * decodeChannel(s[0].get<double>(), bits), scale * decodeChannel(s[1].get<double>(), bits),
                     decodeChannel(s[2].get<double>(), bits)};
        }
        Frame<double> f = shadingFrame(n, t, w, front, hasTexel ? &texel : nullptr);
        double e = std::max({length(f.t - v3(c.at("T"))), length(f.b - v3(c.at("B"))), length(f.n - v3(c.at("N")))});
        g_table["frames double"].note(e, rtol + 1e-15, id);   // unit vectors: relative = absolute
        Vec3<float> tf(as<float>(t)), nf(as<float>(n)), texf(as<float>(texel));
        Frame<float> ff = shadingFrame(nf, tf, float(w), front, hasTexel ? &texf : nullptr);
        Frame<double> fr = shadingFrame(roundF(n), roundF(t), w, front, hasTexel ? &texel : nullptr);
        double ef = std::max({length(Vec3<double>(ff.t) - fr.t), length(Vec3<double>(ff.b) - fr.b), length(Vec3<double>(ff.n) - fr.n)});
        // a few float32 ulps of unit vectors (normalize, Gram–Schmidt, cross), magnified by 1 / |T0 − (T0·N)N|
        // relative to |T0| where the tangent is nearly parallel to N (the remainder's direction is ill-conditioned)
        Vec3<double> nn = normalize(n), rest = t - nn * dot(t, nn);
        double cond = std::max(1.0, length(t) / std::max(length(rest), 1e-300));
        g_table["frames float"].note(ef, 1e-6 * std::min(cond, 1e4), id);
    }
}

void runUvTransforms(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        const json& t = c.at("transform");
        Vec2<double> off = t.contains("offset") ? v2(t["offset"]) : Vec2<double>{0, 0};
        Vec2<double> sc = t.contains("scale") ? v2(t["scale"]) : Vec2<double>{1, 1};
        double r = t.value("rotation", 0.0);
        Vec2<double> got = transformTexCoord(v2(c.at("uv")), off, r, sc);
        Vec2<double> want = v2(c.at("uvTransformed"));
        g_table["uvTransforms double"].note(length(got - want), rtol * std::max(1.0, length(want)) + 1e-15, "uvTransforms/" + std::to_string(i));
    }
}

// ---------------------------------------------------------------- format 2: images and lookups, spec §6.5

// Spec §6.5's filtering precision: a filtered value may differ from the exact bilinear average by
// 2^-8 of the footprint's range (8 bits of sub-texel weight) plus 2^-16 (a 16-bit code).
constexpr double kFilterWeight = 1.0 / 256.0;
constexpr double kFilterAtol = 1.0 / 65536.0;
// Unit-scale outputs (Δ, axes, uv) carry a few float32 ulps of their own arithmetic (normalize,
// rotate, clamp): 2e-6 is 30 ulps of 1, the bound the viewer's format-2 tests use.
constexpr double kUnitAtol = 2e-6;

// A stored image of the file: codes → c / (2^b − 1), row-major from the top row, interleaved.
struct VectorImage {
    int width = 0, height = 0, channels = 0, bits = 8;
    std::vector<double> values;
    template <typename T, size_t N>
    std::array<T, N> texel(int i, int j) const
    {
        std::array<T, N> out{};
        for (size_t c = 0; c < N && c < size_t(channels); ++c) {
            out[c] = T(values[(size_t(j) * size_t(width) + size_t(i)) * size_t(channels) + c]);
        }
        return out;
    }
    template <typename T, size_t N>
    std::array<T, N> lookup(Vec2<T> uv, int wrapS, int wrapT) const
    {
        auto fetch = [this](int i, int j) { return texel<T, N>(i, j); };
        return bilinear<T, N>(fetch, width, height, uv, wrapS, wrapT);
    }
    // max − min per channel over the 2 × 2 footprint at uv (what §6.5's latitude scales with)
    std::array<double, 3> footprintRange(Vec2<double> uv, int wrapS, int wrapT) const
    {
        Footprint<double> f = footprint(uv, width, height, wrapS, wrapT);
        std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300}, out{};
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
                std::array<double, 3> v = texel<double, 3>(f.i[dx], f.j[dy]);
                for (size_t c = 0; c < 3; ++c) {
                    lo[c] = std::min(lo[c], v[c]);
                    hi[c] = std::max(hi[c], v[c]);
                }
            }
        for (size_t c = 0; c < 3; ++c) out[c] = f.valid ? hi[c] - lo[c] : 0.0;
        return out;
    }
    double maxRange(Vec2<double> uv, int wrapS, int wrapT) const
    {
        std::array<double, 3> r = footprintRange(uv, wrapS, wrapT);
        return std::max({r[0], r[1], r[2]});
    }
};

std::map<std::string, VectorImage> g_images;

// `images` is the input of three sections: each must hold height · width · channels codes within
// [0, 2^bits − 1], 1 to 4 channels of 8 or 16 bits; a malformed image fails here, not later.
void runImages(const json& images)
{
    for (auto it = images.begin(); it != images.end(); ++it) {
        const json& m = it.value();
        VectorImage img;
        img.width = m.at("width").get<int>();
        img.height = m.at("height").get<int>();
        img.channels = m.at("channels").get<int>();
        img.bits = m.at("bits").get<int>();
        const json& data = m.at("data");
        bool ok = img.width > 0 && img.height > 0 && img.channels >= 1 && img.channels <= 4 &&
                  (img.bits == 8 || img.bits == 16) &&
                  data.size() == size_t(img.width) * size_t(img.height) * size_t(img.channels);
        double maxCode = double((1u << img.bits) - 1u);
        for (const json& code : data) {
            double c = code.get<double>();
            ok = ok && c >= 0.0 && c <= maxCode && c == std::floor(c);
            img.values.push_back(c / maxCode);
        }
        g_table["images"].note(ok ? 0.0 : 1.0, 0.0, "images/" + it.key());
        g_images[it.key()] = img;
    }
}

const VectorImage& imageOf(const json& c, const std::string& id)
{
    auto it = g_images.find(c.at("image").get<std::string>());
    if (it == g_images.end()) throw std::runtime_error(id + ": /image: not in the file's images");
    return it->second;
}

// |got − want| over the larger magnitude, less the file's atol: the relative error of a vector.
double relErrVec(double diff, double a, double b)
{
    if (diff == 0.0) {
        return 0.0;
    }
    double scale = std::max({a, b, 1e-300});
    g_raw = std::max(g_raw, diff / scale);
    return std::max(diff - g_atol, 0.0) / scale;
}

// A KHR_texture_transform object of the file (or null) as uv' = offset + R(−r) diag(scale) uv, eq. (20).
struct UvTransform {
    bool present = false;
    Vec2<double> offset{0, 0}, scale{1, 1};
    double rotation = 0.0;
    explicit UvTransform(const json& t)
    {
        if (t.is_null()) return;
        present = true;
        if (t.contains("offset")) offset = v2(t["offset"]);
        if (t.contains("scale")) scale = v2(t["scale"]);
        rotation = t.value("rotation", 0.0);
    }
    UvTransform rounded() const
    {
        UvTransform r = *this;
        r.offset = roundF(offset);
        r.scale = roundF(scale);
        r.rotation = double(float(rotation));
        return r;
    }
    template <typename T>
    Vec2<T> apply(Vec2<T> uv) const
    {
        if (!present) return uv;
        return transformTexCoord(uv, Vec2<T>(offset), T(rotation), Vec2<T>(scale));
    }
    template <typename T>
    DeltaTransform<T> delta() const   // eq. (21): the rotation and the signs of the scale
    {
        return {T(rotation), T(scale.x < 0 ? -1.0 : 1.0), T(scale.y < 0 ? -1.0 : 1.0)};
    }
};

void runSampling(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "sampling/" + std::to_string(i) + " [" + c.at("image").get<std::string>() + "]";
        const VectorImage& img = imageOf(c, id);
        int ws = c.at("wrapS").get<int>(), wt = c.at("wrapT").get<int>();
        Vec2<double> uv = v2(c.at("uv"));
        Vec3<double> want = v3(c.at("value"));
        std::array<double, 3> got = img.lookup<double, 3>(uv, ws, wt);
        double e = 0.0;
        for (int k = 0; k < 3; ++k) e = std::max(e, relErr(got[size_t(k)], (&want.x)[k]));
        g_table["sampling double"].note(e, rtol, id);
        // float: the same lookup on float texels at the float-rounded uv, against the file's value,
        // within §6.5's filtering precision (the footprint taken at the rounded uv).
        Vec2<double> uvR = roundF(uv);
        std::array<float, 3> gotF = img.lookup<float, 3>(Vec2<float>(uvR), ws, wt);
        std::array<double, 3> range = img.footprintRange(uvR, ws, wt);
        double ratio = 0.0, rel = 0.0;
        for (size_t k = 0; k < 3; ++k) {
            double w = (&want.x)[k], diff = std::abs(double(gotF[k]) - w);
            double allowed = kFilterWeight * range[k] + kFilterAtol;
            ratio = std::max(ratio, diff / allowed);
            rel = std::max(rel, relErr(double(gotF[k]), w));
        }
        // judged by |error| / allowed ≤ 1; the table shows the relative error
        Worst& row = g_table["sampling float"];
        row.judge(rel, ratio, id);
    }
}

// The scratch map's whole lookup (spec §3.4, §6.5): uv' by eq. (20), the bilinear value, n = 2v − 1
// (eq. (18)), then eq. (19)–(22) with the transform's rotation and scale signs.
template <typename T>
Vec2<T> scratchLookup(const VectorImage& img, int ws, int wt, Vec2<T> uv, const UvTransform& tr, T scale)
{
    std::array<T, 3> v = img.lookup<T, 3>(tr.apply(uv), ws, wt);
    Vec3<T> n{decodeNormalized(v[0]), decodeNormalized(v[1]), decodeNormalized(v[2])};
    return scratchDelta(n, scale, tr.delta<T>());
}

void runScratchLookups(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "scratchLookups/" + std::to_string(i) + " [" + c.at("image").get<std::string>() + "]";
        const VectorImage& img = imageOf(c, id);
        int ws = c.at("wrapS").get<int>(), wt = c.at("wrapT").get<int>();
        UvTransform tr(c.at("transform"));
        double scale = c.at("scale").get<double>();
        Vec2<double> uv = v2(c.at("uv")), want = v2(c.at("delta"));
        Vec2<double> got = scratchLookup(img, ws, wt, uv, tr, scale);
        g_table["scratchLookups double"].note(relErrVec(length(got - want), length(want), length(got)), rtol, id);
        // float at the rounded inputs against the double lookup there; latitude: §6.5's filtering
        // precision on the decoded vector (2 × the value's), through the normalization of eq. (19)
        // (gain ≤ 1/|n_s| ≤ 2) and the scale, plus float ulps of the unit result.
        UvTransform trR = tr.rounded();
        Vec2<double> uvR = roundF(uv);
        double scaleR = double(float(scale));
        Vec2<double> ref = scratchLookup(img, ws, wt, uvR, trR, scaleR);
        Vec2<double> gotF(scratchLookup(img, ws, wt, Vec2<float>(uvR), trR, float(scaleR)));
        double spread = 2.0 * img.maxRange(trR.apply(uvR), ws, wt);
        double allowed = kUnitAtol + 2.0 * std::max(1.0, std::abs(scaleR)) * (kFilterWeight * spread + 2.0 * kFilterAtol);
        Worst& row = g_table["scratchLookups float"];
        double diff = length(gotF - ref);
        row.judge(relErrVec(diff, length(ref), length(gotF)), diff / allowed, id);
    }
}

// One GGX parameter case against the file: α_t, α_b, the floored widths and the axis.
double ggxError(const GgxParameters<double>& g, const json& c)
{
    Vec2<double> fl = g.floored();
    return std::max({relErr(g.alphaT, c.at("alphaT").get<double>()), relErr(g.alphaB, c.at("alphaB").get<double>()),
                     relErr(fl.x, c.at("alphaFloored").at(0).get<double>()),
                     relErr(fl.y, c.at("alphaFloored").at(1).get<double>()),
                     relErrVec(length(g.axis - v2(c.at("axis"))), 1.0, 1.0)});
}

// The float result against the double one: |Δα| / allowed and |Δaxis| / allowed, the larger.
double ggxFloatRatio(const GgxParameters<float>& f, const GgxParameters<double>& d, double allowed)
{
    Vec2<double> ff(f.floored()), df = d.floored();
    return std::max({std::abs(double(f.alphaT) - d.alphaT), std::abs(double(f.alphaB) - d.alphaB),
                     std::abs(ff.x - df.x), std::abs(ff.y - df.y), length(Vec2<double>(f.axis) - d.axis)}) / allowed;
}

double ggxFloatRel(const GgxParameters<float>& f, const GgxParameters<double>& d)
{
    return std::max({relErr(double(f.alphaT), d.alphaT), relErr(double(f.alphaB), d.alphaB),
                     length(Vec2<double>(f.axis) - d.axis)});
}

void runGgxParameters(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "ggxParameters/" + std::to_string(i);
        double strength = 0.0, rotation = 0.0;
        if (!c.at("anisotropy").is_null()) {
            strength = c["anisotropy"].value("anisotropyStrength", 0.0);
            rotation = c["anisotropy"].value("anisotropyRotation", 0.0);
        }
        bool hasTexel = !c.at("anisotropyTexel").is_null();
        std::array<double, 3> texel{};
        if (hasTexel) texel = {c["anisotropyTexel"][0].get<double>(), c["anisotropyTexel"][1].get<double>(), c["anisotropyTexel"][2].get<double>()};
        double roughness = c.at("roughness").get<double>();
        GgxParameters<double> g = khrAnisotropy(roughness, strength, rotation, hasTexel ? &texel : nullptr);
        g_table["ggxParameters double"].note(ggxError(g, c), rtol + 1e-15, id);
        // float at the rounded inputs: α = r² and mix(α, 1, s²) cost a few ulps; the direction's
        // normalization gains 1/|2c − 1| (a texel next to the zero direction), bounded at 1e3 here.
        std::array<double, 3> texR{double(float(texel[0])), double(float(texel[1])), double(float(texel[2]))};
        std::array<float, 3> texF{float(texel[0]), float(texel[1]), float(texel[2])};
        double rR = double(float(roughness)), sR = double(float(strength)), rotR = double(float(rotation));
        GgxParameters<double> ref = khrAnisotropy(rR, sR, rotR, hasTexel ? &texR : nullptr);
        GgxParameters<float> f = khrAnisotropy(float(rR), float(sR), float(rotR), hasTexel ? &texF : nullptr);
        double gain = hasTexel ? std::min(1e3, 1.0 / std::max(std::hypot(2 * texR[0] - 1, 2 * texR[1] - 1), 1e-3)) : 1.0;
        Worst& row = g_table["ggxParameters float"];
        row.note(ggxFloatRel(f, ref), 1e300, id);
        double ratio = ggxFloatRatio(f, ref, kUnitAtol * std::max(1.0, gain));
        if (ratio > 1.0) row.note(ratio, 1.0, id + " (beyond float ulps)");
    }
}

// KHR_materials_anisotropy's texture through a texture transform (the lookup moves, the stored
// direction does not turn, spec §3.2), then eq. (9), (10).
template <typename T>
GgxParameters<T> anisotropyLookup(const VectorImage& img, int ws, int wt, Vec2<T> uv, const UvTransform& tr, T roughness,
                                  T strength, T rotation)
{
    std::array<T, 3> texel = img.lookup<T, 3>(tr.apply(uv), ws, wt);
    return khrAnisotropy(roughness, strength, rotation, &texel);
}

void runAnisotropyLookups(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "anisotropyLookups/" + std::to_string(i);
        const VectorImage& img = imageOf(c, id);
        int ws = c.at("wrapS").get<int>(), wt = c.at("wrapT").get<int>();
        UvTransform tr(c.at("transform"));
        const json& a = c.at("anisotropy");
        double roughness = c.at("roughness").get<double>(), strength = a.at("anisotropyStrength").get<double>(),
               rotation = a.at("anisotropyRotation").get<double>();
        Vec2<double> uv = v2(c.at("uv"));
        GgxParameters<double> g = anisotropyLookup(img, ws, wt, uv, tr, roughness, strength, rotation);
        g_table["anisotropyLookups double"].note(ggxError(g, c), rtol, id);
        // float at the rounded inputs; latitude: §6.5's filtering precision on the texel, through
        // 2c − 1 (gain 2) and the direction's normalization (gain 1/|2c − 1|) or the strength.
        UvTransform trR = tr.rounded();
        Vec2<double> uvR = roundF(uv);
        double rR = double(float(roughness)), sR = double(float(strength)), rotR = double(float(rotation));
        GgxParameters<double> ref = anisotropyLookup(img, ws, wt, uvR, trR, rR, sR, rotR);
        GgxParameters<float> f = anisotropyLookup(img, ws, wt, Vec2<float>(uvR), trR, float(rR), float(sR), float(rotR));
        Vec2<double> at = trR.apply(uvR);
        std::array<double, 3> texel = img.lookup<double, 3>(at, ws, wt);
        double gain = 2.0 / std::max(std::hypot(2 * texel[0] - 1, 2 * texel[1] - 1), 1e-3);
        double allowed = kUnitAtol + std::max(gain, 2.0) * (kFilterWeight * img.maxRange(at, ws, wt) + kFilterAtol);
        Worst& row = g_table["anisotropyLookups float"];
        row.note(ggxFloatRel(f, ref), 1e300, id);
        double ratio = ggxFloatRatio(f, ref, allowed);
        if (ratio > 1.0) row.note(ratio, 1.0, id + " (beyond §6.5's latitude)");
    }
}

// Eq. (19) validity (|n_s|² ≥ 0.25, n_s.z > 0) and the eq. (22) clamp, probed 1e-3 either side.
void runThresholds(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "thresholds/" + std::to_string(i) + " (" + c.at("probe").get<std::string>() + ")";
        Vec3<double> n = v3(c.at("n"));
        double scale = c.at("scale").get<double>();
        Vec2<double> want = v2(c.at("delta"));
        Vec2<double> got = scratchDelta(n, scale);
        g_table["thresholds double"].note(relErrVec(length(got - want), length(want), length(got)), rtol, id);
        // float: the probes sit 1e-3 from each threshold, far outside float rounding, so the float
        // result must take the file's side: within float ulps of the stored Δ (0 where it is 0).
        Vec2<double> gotF(scratchDelta(as<float>(n), float(scale)));
        double diff = length(gotF - want);
        bool sameSide = (length(want) == 0.0) == (length(gotF) == 0.0);
        Worst& row = g_table["thresholds float"];
        row.judge(relErrVec(diff, length(want), length(gotF)), sameSide ? diff / kUnitAtol : 1e300, id);
    }
}

// uv' of eq. (20); float: within a few float32 ulps of the magnitudes that enter it.
void runUvTransformsFloat(const json& cases)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        UvTransform tr(c.at("transform"));
        UvTransform trR = tr.rounded();
        Vec2<double> uvR = roundF(v2(c.at("uv")));
        Vec2<double> ref = trR.apply(uvR);
        Vec2<double> got(trR.apply(Vec2<float>(uvR)));
        double magnitude = length(trR.offset) + length(trR.scale) * length(uvR) + 1.0;
        double diff = length(got - ref);
        Worst& row = g_table["uvTransforms float"];
        std::string id = "uvTransforms/" + std::to_string(i);
        row.note(relErrVec(diff, length(ref), length(got)), 1e300, id);
        double allowed = 8.0 * kFloatEpsilon * magnitude;   // 8 roundings: scale, rotate (2 products, a sum), offset
        if (diff > allowed) row.note(diff / allowed, 1.0, id + " (beyond float ulps)");
    }
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: test_vectors conformance/vectors/brdf.json\n");
        return 2;
    }
    std::ifstream in(argv[1]);
    if (!in) {
        std::fprintf(stderr, "%s: cannot open\n", argv[1]);
        return 2;
    }
    json doc = json::parse(in);
    double rtol = fileRtol(doc);
    std::printf("%s: format %s, float64 tolerance %.3g relative\n", argv[1], doc.value("format", json()).dump().c_str(), rtol);
    int unknown = 0;
    if (doc.contains("images")) runImages(doc["images"]);   // the input of sampling and the lookups
    for (auto it = doc.begin(); it != doc.end(); ++it) {
        const std::string& name = it.key();
        g_detail.clear();
        if (name == "texels") runTexels(*it, rtol);
        else if (name == "warps") runWarps(*it, rtol);
        else if (name == "brdf") runBrdf(*it, rtol);
        else if (name == "frames") runFrames(*it, rtol);
        else if (name == "uvTransforms") {
            runUvTransforms(*it, rtol);
            runUvTransformsFloat(*it);
        }
        else if (name == "ggxParameters") runGgxParameters(*it, rtol);
        else if (name == "sampling") runSampling(*it, rtol);
        else if (name == "scratchLookups") runScratchLookups(*it, rtol);
        else if (name == "anisotropyLookups") runAnisotropyLookups(*it, rtol);
        else if (name == "thresholds") runThresholds(*it, rtol);
        else if (name == "images") continue;   // read first, above
        else if (name != "format" && name != "about" && name != "tolerance") {
            ++unknown;
            std::printf("skipped unknown section '%s' (%zu %s)\n", name.c_str(), it->size(), it->is_array() ? "cases" : "entries");
        }
    }
    std::printf("%-28s %8s %8s %8s %12s  %s\n", "category", "checked", "skipped", "failed", "worst err", "at");
    int failures = 0;
    for (const auto& [name, w] : g_table) {
        std::printf("%-28s %8d %8d %8d %12.3g  %s\n", name.c_str(), w.checked, w.skipped, w.failures, w.error, w.where.c_str());
        failures += w.failures;
    }
    std::printf("unknown sections skipped: %d\n", unknown);
    if (g_table.empty()) {
        std::printf("no known section found\n");
        return 1;
    }
    std::printf("%s\n", failures == 0 ? "all vector cases pass" : "vector cases FAIL");
    return failures == 0 ? 0 : 1;
}
