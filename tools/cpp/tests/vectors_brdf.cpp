// The vector test's format-1 sections: texels (eq. (18)–(22)), warps (eq. (26)–(31)) and brdf
// (eq. (12)–(17)); the file's header comment (test_vectors.cpp) gives the float bounds.

#include "vectors_common.hpp"

#include <cstdio>

namespace vectors {

namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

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

}  // namespace vectors
