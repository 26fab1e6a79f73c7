// burnish-cpp-bench: BRDF evaluations per second of thread CPU time, one thread, of BRDF_Scratched (spec eq. (15))
// on the inputs of conformance/vectors/brdf.json (every brdf case, cycled), in float and double.
// A benchmark: it prints figures and exits 0; nothing is asserted about speed.
//   burnish-cpp-bench conformance/vectors/brdf.json
//   burnish-cpp-bench --seconds 2 --json conformance/vectors/brdf.json   (what `burnish bench cpp` reads)

#include "burnish/burnish.hpp"

#include <nlohmann/json.hpp>

#include <ctime>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

using namespace burnish;

namespace {

template <typename T>
struct Case {
    ShadingInputs<T> in;
    Vec3<T> l, v;
};

template <typename T>
std::vector<Case<T>> parse(const nlohmann::json& doc, const std::string& only)
{
    std::vector<Case<T>> out;
    for (const auto& c : doc.at("brdf")) {
        std::string d = c.at("distribution").get<std::string>();
        if (!only.empty() && d != only) continue;
        Case<T> k;
        k.in.lobe.distribution = d == "ward" ? Distribution::Ward : d == "ggx" ? Distribution::GGX : Distribution::AshikhminShirley;
        k.in.lobe.a = T(c.at("params")[0].get<double>());
        k.in.lobe.b = T(c.at("params")[1].get<double>());
        k.in.theta = T(c.at("rotation").get<double>());
        std::string m = c.at("deformation").get<std::string>();
        k.in.deformation = m == "none" ? Deformation::None : m == "linear" ? Deformation::Linear : Deformation::Smooth;
        k.in.energyConserving = c.at("energyConserving").get<bool>();
        k.in.delta = {T(c["delta"][0].get<double>()), T(c["delta"][1].get<double>())};
        k.in.baseColor = {T(c["baseColor"][0].get<double>()), T(c["baseColor"][1].get<double>()), T(c["baseColor"][2].get<double>())};
        k.in.metallic = T(c.at("metallic").get<double>());
        k.l = {T(c["l"][0].get<double>()), T(c["l"][1].get<double>()), T(c["l"][2].get<double>())};
        k.v = {T(c["v"][0].get<double>()), T(c["v"][1].get<double>()), T(c["v"][2].get<double>())};
        out.push_back(k);
    }
    return out;
}

// CPU time of this thread: the figure is per core even on a loaded machine.
double threadSeconds()
{
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

template <typename T>
double evalsPerSecond(const std::vector<Case<T>>& cases, double seconds)
{
    volatile T sink = 0;
    size_t evals = 0;
    double start = threadSeconds();
    double elapsed = 0.0;
    while (elapsed < seconds) {
        T acc = 0;
        for (const Case<T>& c : cases) {
            Vec3<T> f = BRDF_Scratched(c.l, c.v, c.in);
            acc += f.x + f.y + f.z;
        }
        sink = sink + acc;
        evals += cases.size();
        elapsed = threadSeconds() - start;
    }
    return double(evals) / elapsed;
}

}  // namespace

int main(int argc, char** argv)
{
    double seconds = 1.0;
    bool asJson = false;
    std::string path;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) seconds = std::stod(argv[++i]);
        else if (std::strcmp(argv[i], "--json") == 0) asJson = true;
        else if (std::strcmp(argv[i], "--help") == 0) {
            std::printf("usage: burnish-cpp-bench [--seconds S] [--json] conformance/vectors/brdf.json\n");
            return 0;
        } else path = argv[i];
    }
    std::ifstream in(path);
    if (path.empty() || !in) {
        std::fprintf(stderr, "usage: burnish-cpp-bench [--seconds S] [--json] conformance/vectors/brdf.json\n");
        return 2;
    }
    nlohmann::json doc = nlohmann::json::parse(in);
    std::map<std::string, std::pair<double, double>> results;   // name -> (float, double)
    for (const std::string& only : {std::string(""), std::string("ashikhmin-shirley"), std::string("ward"), std::string("ggx")}) {
        auto f = parse<float>(doc, only);
        auto d = parse<double>(doc, only);
        results[only.empty() ? "all" : only] = {evalsPerSecond(f, seconds / 4), evalsPerSecond(d, seconds / 4)};
    }
    if (asJson) {
        nlohmann::json out;
        for (const auto& [name, r] : results) out[name] = {{"float", r.first}, {"double", r.second}};
        std::printf("%s\n", out.dump().c_str());
    } else {
        std::printf("BRDF_Scratched on the %zu brdf vector inputs, one thread (evaluations/s)\n", doc.at("brdf").size());
        for (const auto& [name, r] : results) std::printf("  %-18s float %10.3g   double %10.3g\n", name.c_str(), r.first, r.second);
    }
    return 0;
}
