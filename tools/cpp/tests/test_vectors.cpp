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

// The sections are in vectors_brdf.cpp, vectors_frames.cpp and vectors_lookups.cpp; the helpers
// they share in vectors_common.hpp.

#include "vectors_common.hpp"

#include <cstdio>
#include <fstream>

namespace vectors {
namespace {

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

}  // namespace
}  // namespace vectors

using namespace vectors;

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
