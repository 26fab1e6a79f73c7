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
// Skipped as §6.2 says: the energy factor at the cone point p' = C' (flagged brdf groups and the
// linear and smooth warps groups), and case 2 of the flagged smooth brdf groups (the rim, where
// the 1/h_z factor magnifies input rounding beyond any useful bound).
// Unknown sections (vectors "format 2" adds some) are counted and reported, not failed.

#include "burnish/burnish.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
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

struct Worst {
    double error = 0.0;
    int failures = 0, checked = 0, skipped = 0;
    std::string where;
    void note(double e, double tol, const std::string& id)
    {
        ++checked;
        if (e > error || std::isnan(e)) {
            error = e;
            where = id;
        }
        if (!(e <= tol)) {
            ++failures;
            if (failures <= 5) {
                std::printf("  FAIL %s: error %.3g > tolerance %.3g%s\n", id.c_str(), e, tol, g_detail.c_str());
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
    double diff = std::max(std::abs(got - want) - g_atol, 0.0);
    return diff / std::max({std::abs(want), std::abs(got), 1e-300});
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

// ---------------------------------------------------------------- texels, eq. (16)–(19)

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

// ---------------------------------------------------------------- warps, eq. (22)–(26)

void runWarps(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "warps/" + std::to_string(i) + " (" + c.at("mode").get<std::string>() + ")";
        Deformation mode = parseMode(c.at("mode").get<std::string>());
        Vec3<double> h = v3(c.at("h"));
        Vec2<double> delta = v2(c.at("delta"));
        bool cone = c.value("conePoint", false);
        Vec2<double> p = unwarp(h, delta, mode);
        Vec2<double> wantP = v2(c.at("p"));
        g_table["warps.p double"].note(length(p - wantP), rtol, id);
        double factor = energyFactor(h, p, delta, mode);
        double wantFactor = c.at("energyFactor").get<double>();
        bool skipFactor = cone && mode != Deformation::None;   // §6.2: set by rounding there
        auto factorOf = [&](Vec3<double> g) { return energyFactor(g, unwarp(g, delta, mode), delta, mode); };
        if (skipFactor) {
            ++g_table["warps.energyFactor double"].skipped;
            ++g_table["warps.energyFactor float"].skipped;
        } else {
            double cond = logGradient(h, factorOf) * kDoubleRounding;
            g_table["warps.energyFactor double"].note(relErr(factor, wantFactor), rtol + cond, id);
        }
        // float
        Vec3<double> hr = roundF(h);
        Vec2<double> dr = roundF(delta);
        Vec3<float> hf = as<float>(hr);
        Vec2<float> df = as<float>(dr);
        Vec2<double> pRef = unwarp(hr, dr, mode);
        Vec2<double> pF(unwarp(hf, df, mode));
        double unwarpBound = length(dr) > 0.9 ? kFloatUnwarpAtClamp : kFloatUnwarp;
        g_table["warps.p float"].note(length(pF - pRef), unwarpBound, id);
        if (!skipFactor) {
            double ref = energyFactor(hr, pRef, dr, mode);
            double got = energyFactor(hf, unwarp(hf, df, mode), df, mode);
            double cond = logGradient(hr, factorOf) * unwarpBound;
            g_table["warps.energyFactor float"].note(relErr(got, ref), kFloatBase + cond, id);
        }
    }
}

// ---------------------------------------------------------------- brdf, eq. (10)–(15)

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
        bool cone = c.value("conePoint", false);
        bool flagged = b.in.energyConserving && b.in.deformation != Deformation::None;
        bool skip = (flagged && cone) ||
                    (b.in.energyConserving && b.in.deformation == Deformation::Smooth && indexInGroup[i] == 2);
        const char* cat = b.in.lobe.distribution == Distribution::AshikhminShirley ? "brdf.AS"
                        : b.in.lobe.distribution == Distribution::Ward ? "brdf.Ward" : "brdf.GGX";
        std::string catD = std::string(cat) + ".D", catF = std::string(cat) + ".f";
        if (skip) {
            for (const char* p : {" double", " float"}) {
                ++g_table[catD + p].skipped;
                ++g_table[catF + p].skipped;
            }
            continue;
        }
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
    for (auto it = doc.begin(); it != doc.end(); ++it) {
        const std::string& name = it.key();
        if (name == "texels") runTexels(*it, rtol);
        else if (name == "warps") runWarps(*it, rtol);
        else if (name == "brdf") runBrdf(*it, rtol);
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
