// Checks of the math library beyond the stored vectors: the normalizations of spec §3.2, the
// warps' inverses (eq. (20)–(24), (27)), the samplers' densities (eq. (28), (31)–(33)) and the
// fallback roughness (eq. (29)), each in the configuration its name gives.

#include "burnish/burnish.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace burnish;

namespace {

int g_failures = 0;

void check(bool ok, const std::string& what, double value, double limit)
{
    std::printf("%-4s %-72s %.3g (limit %.3g)\n", ok ? "ok" : "FAIL", what.c_str(), value, limit);
    if (!ok) ++g_failures;
}

// ∫ g(p) dA over the disk in polar coordinates about the origin, midpoint rule; ρ = 1 − s²
// substitution concentrates nodes at the rim where h_z → 0.
double integrateDisk(const std::function<double(Vec3<double>)>& g, int nr = 1200, int nphi = 720)
{
    double sum = 0.0;
    for (int i = 0; i < nr; ++i) {
        double s = (i + 0.5) / nr;          // z = s: uniform in z concentrates nothing; use r = √(1 − z²)
        double z = s, r = std::sqrt(1.0 - z * z);
        double drdz = z / r;                // |dr/dz|
        for (int j = 0; j < nphi; ++j) {
            double phi = kTwoPi<double> * (j + 0.5) / nphi;
            Vec3<double> h{r * std::cos(phi), r * std::sin(phi), z};
            sum += g(h) * r * drdz;
        }
    }
    return sum * (1.0 / nr) * (kTwoPi<double> / nphi);
}

void normalizations()
{
    // spec §3.2 table: ∫ D (h·n) dω = ∫ D dA.
    Lobe<double> as{Distribution::AshikhminShirley, 10.0, 100.0};
    double iAs = integrateDisk([&](Vec3<double> h) { return D_Material(h.xy(), as); });
    double want = std::sqrt(11.0 * 101.0 / (12.0 * 102.0));
    check(std::abs(iAs - want) < 2e-4, "AS e=(10,100): ∫D dA = √((ex+1)(ey+1)/((ex+2)(ey+2))) = 0.9527 (§3.2)", std::abs(iAs - want), 2e-4);
    Lobe<double> ward{Distribution::Ward, 0.408, 0.140};
    double iWard = integrateDisk([&](Vec3<double> h) { return D_Material(h.xy(), ward); });
    check(std::abs(iWard - 1.0) < 2e-4, "Ward α=(0.408,0.140): ∫D dA = 1 (§3.2)", std::abs(iWard - 1.0), 2e-4);
    Lobe<double> ggx{Distribution::GGX, 0.408, 0.140};
    double iGgx = integrateDisk([&](Vec3<double> h) { return D_Material(h.xy(), ggx); });
    check(std::abs(iGgx - 1.0) < 2e-4, "GGX α=(0.408,0.140): ∫D dA = 1 (§3.2)", std::abs(iGgx - 1.0), 2e-4);
    // §3.6: the linear warp keeps ∫D' dA exactly (1.00000), the smooth one loses 1.15 % at |Δ| = 0.2.
    Vec2<double> delta{0.2 * std::cos(kPi<double> / 6), 0.2 * std::sin(kPi<double> / 6)};
    double lin = integrateDisk([&](Vec3<double> h) { return D_Deformed(h, delta, 0.0, as, Deformation::Linear, false); }) / want;
    check(std::abs(lin - 1.0) < 5e-4, "AS linear |Δ|=0.2 at 30°: ∫D' dA / ∫D dA = 1.00000 (§3.6)", std::abs(lin - 1.0), 5e-4);
    double smooth = integrateDisk([&](Vec3<double> h) { return D_Deformed(h, delta, 0.0, as, Deformation::Smooth, false); }) / want;
    check(std::abs(smooth - 0.98852) < 5e-4, "AS smooth |Δ|=0.2 at 30°: ∫D' dA / ∫D dA = 0.98852 (§3.6)", std::abs(smooth - 0.98852), 5e-4);
    double smoothEc = integrateDisk([&](Vec3<double> h) { return D_Deformed(h, delta, 0.0, as, Deformation::Smooth, true); }) / want;
    check(std::abs(smoothEc - 1.0) < 5e-4, "AS smooth + energyConserving |Δ|=0.2: ∫D' dA / ∫D dA = 1.00000 (§3.6)", std::abs(smoothEc - 1.0), 5e-4);
}

void inverses()
{
    std::mt19937_64 rng(20261213);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worstLin = 0.0, worstExact = 0.0;
    for (int i = 0; i < 20000; ++i) {
        double r = std::sqrt(u(rng)) * 0.999, phi = kTwoPi<double> * u(rng);
        double dr = 0.99 * u(rng), dphi = kTwoPi<double> * u(rng);
        Vec2<double> delta{dr * std::cos(dphi), dr * std::sin(dphi)};
        Vec3<double> h{r * std::cos(phi), r * std::sin(phi), std::sqrt(1.0 - r * r)};
        Vec2<double> p2 = warpLinear(h, delta);
        double z2 = 1.0 - dot(p2, p2);
        if (z2 > 0) {
            Vec2<double> back = unwarpLinear(Vec3<double>{p2.x, p2.y, std::sqrt(z2)}, delta);
            worstLin = std::max(worstLin, length(back - h.xy()));
        }
        Vec2<double> ps = warpSmooth(h, delta);
        double zs = 1.0 - dot(ps, ps);
        if (zs > 1e-6 && jacobianSmooth(h, delta) > 0.0) {   // inside and not folded (§3.5)
            Vec2<double> back = unwarpSmoothExact(Vec3<double>{ps.x, ps.y, std::sqrt(zs)}, delta);
            worstExact = std::max(worstExact, length(back - h.xy()));
        }
    }
    check(worstLin < 1e-12, "T_lin⁻¹(T_lin(p)) = p, eq. (23) exact inverse of eq. (20), |Δ| ≤ 0.99", worstLin, 1e-12);
    check(worstExact < 1e-9, "eq. (27) inverts T_smooth (eq. (21)) where it does not fold, |Δ| ≤ 0.99", worstExact, 1e-9);
}

// A sampler's density against its samples: a 16 × 16 histogram of p' = h'.xy over [−1, 1]²
// compared with n ∫_bin pdf dω, the integral by a 1000 × 1000 midpoint rule of pdf / z dA
// (dω = dA / z, spec §3.1). The smooth mode loses the samples it pushes past the rim (§3.7), so
// there the kept share is compared with ∫ pdf dω as well.
void samplers()
{
    const int n = 400000, bins = 16, grid = 1000;
    struct Case { const char* name; Lobe<double> lobe; Vec2<double> delta; Deformation mode; };
    Case cases[] = {
        {"AS e=(30,4) undeformed", {Distribution::AshikhminShirley, 30, 4}, {0, 0}, Deformation::None},
        {"Ward α=(0.3,0.1) linear |Δ|=0.4", {Distribution::Ward, 0.3, 0.1}, {0.4, 0.0}, Deformation::Linear},
        {"GGX α=(0.3,0.1) smooth |Δ|=0.4", {Distribution::GGX, 0.3, 0.1}, {0.2, 0.35}, Deformation::Smooth},
        {"AS e=(20,20) smooth |Δ|=0.6", {Distribution::AshikhminShirley, 20, 20}, {-0.3, 0.52}, Deformation::Smooth},
    };
    for (const Case& c : cases) {
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::vector<double> observed(bins * bins, 0.0), expected(bins * bins, 0.0);
        double worstPdf = 0.0;
        int kept = 0;
        for (int i = 0; i < n; ++i) {
            HalfVectorSample<double> s = sampleDeformed(u(rng), u(rng), c.lobe, 0.3, c.delta, c.mode);
            if (!s.valid) continue;
            ++kept;
            int bx = std::min(bins - 1, int((s.h.x + 1) * 0.5 * bins)), by = std::min(bins - 1, int((s.h.y + 1) * 0.5 * bins));
            observed[by * bins + bx] += 1;
            double again = pdfDeformed(s.h, c.lobe, 0.3, c.delta, c.mode);
            worstPdf = std::max(worstPdf, std::abs(again - s.pdf) / s.pdf);
        }
        double cell = 2.0 / grid, total = 0.0;
        for (int j = 0; j < grid; ++j) {
            for (int i = 0; i < grid; ++i) {
                double x = -1 + (i + 0.5) * cell, y = -1 + (j + 0.5) * cell, z2 = 1 - x * x - y * y;
                if (z2 <= 0) continue;
                double z = std::sqrt(z2);
                double w = pdfDeformed(Vec3<double>{x, y, z}, c.lobe, 0.3, c.delta, c.mode) / z * cell * cell;
                total += w;
                expected[(j * bins / grid) * bins + i * bins / grid] += w * n;
            }
        }
        double worstZ = 0.0;
        for (int b = 0; b < bins * bins; ++b) {
            // 1 % of the expected count for the midpoint rule's own error at the lobe's peak
            if (expected[b] >= 50) worstZ = std::max(worstZ, std::abs(observed[b] - expected[b]) / (std::sqrt(expected[b]) + 0.01 * expected[b]));
        }
        // z ≤ 5 per bin: with ≤ 256 bins a correct sampler exceeds it with probability ~1e-4; a
        // wrong pdf (e.g. without z(p')/z(p) of eq. (28)) moves whole bins by far more.
        check(worstZ < 5.0, std::string(c.name) + ": histogram vs ∫pdf dω per bin (eq. (28)), worst z", worstZ, 5.0);
        double share = double(kept) / n;
        check(std::abs(total - share) < 5e-3, std::string(c.name) + ": ∫pdf dω = share of kept samples", std::abs(total - share), 5e-3);
        check(worstPdf < 1e-6, std::string(c.name) + ": pdfDeformed(h') = the sampler's pdf (eq. (28))", worstPdf, 1e-6);
    }
}

void hardCases()
{
    Lobe<double> ggx{Distribution::GGX, 0.0, 0.0};   // roughness 0: widths raised to 1e-4 (§3.2)
    double d = D_Deformed(Vec3<double>{0, 0, 1}, Vec2<double>{0, 0}, 0.0, ggx, Deformation::None, false);
    check(std::isfinite(d) && d > 0, "GGX roughness 0 at the pole: finite (α raised to 1e-4, §3.2)", d, 0);
    Lobe<float> flat{Distribution::AshikhminShirley, 0.f, 0.f};
    float rim = D_Deformed(Vec3<float>{1.0f, 0.0f, 1e-6f}, Vec2<float>{0.3f, 0.0f}, 0.f, flat, Deformation::Linear, false);
    check(std::abs(rim - 1.0f / kTwoPi<float>) < 1e-6f, "AS e=0 next to the rim (h_z=1e-6, float): D' = 1/2π (§4.6)", rim, 1.0 / kTwoPi<double>);
    Vec3<float> f = BRDF_Scratched(Vec3<float>{0.6f, 0.0f, 0.8f}, Vec3<float>{-0.6f, 0.0f, -0.8f}, ShadingInputs<float>{});
    check(f.x == 0 && f.y == 0 && f.z == 0, "l = −v: f = 0 (eq. (15))", f.x, 0);
    Vec2<double> clamped = scratchDelta(Vec3<double>{1.0, 1.0 / 255, 1.0 / 255}, 1.0);
    check(std::abs(length(clamped) - 0.99) < 1e-12, "non-unit texel (255,128,128): |Δ| clamped to 0.99 (eq. (19))", length(clamped), 0.99);
    double r = fallbackRoughness(Distribution::AshikhminShirley, 1000.0, 20.0);
    check(std::abs(r - 0.3407) < 1e-4, "fallback roughness of e=(1000,20) = 0.3407 (eq. (29), §2 example)", r, 0.3407);
    check(fallbackRoughness(Distribution::AshikhminShirley, 0.0, 0.0) == 1.0, "fallback roughness of e=0 = 1 (eq. (29))", fallbackRoughness(Distribution::AshikhminShirley, 0.0, 0.0), 1.0);
}

}  // namespace

int main()
{
    normalizations();
    inverses();
    samplers();
    hardCases();
    std::printf("%s\n", g_failures == 0 ? "all math checks pass" : "math checks FAIL");
    return g_failures == 0 ? 0 : 1;
}
