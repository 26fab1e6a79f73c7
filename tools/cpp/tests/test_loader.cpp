// The loader on every sample (each must load), every invalid sample and invalid schema example
// (each must be refused, naming the JSON pointer or byte offset its NAME.expected.txt gives), the
// valid schema examples (each must pass, with the warnings expected), and hostile inputs made
// here: an image header claiming 60000 × 60000 pixels, a node cycle, an accessor past its buffer,
// a GLB whose chunk overruns the file and a URI through a symlink that leaves the folder.
// Built with AddressSanitizer + UBSan (BURNISH_SANITIZE) this is also the sanitizer run.

#include "gltf_loader.hpp"

#include <algorithm>
#include <cstdio>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using burnish::scene::LoadError;

namespace {

int g_failures = 0, g_checks = 0;

void report(bool ok, const std::string& what)
{
    ++g_checks;
    std::printf("%-4s %s\n", ok ? "ok" : "FAIL", what.c_str());
    if (!ok) ++g_failures;
}

std::vector<fs::path> files(const fs::path& folder, const std::vector<std::string>& suffixes)
{
    std::vector<fs::path> out;
    if (!fs::is_directory(folder)) return out;
    for (const auto& e : fs::directory_iterator(folder)) {
        std::string name = e.path().filename().string();
        for (const std::string& s : suffixes)
            if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0 &&
                name.find(".expected") == std::string::npos)
                out.push_back(e.path());
    }
    std::sort(out.begin(), out.end());
    return out;
}

// The pointer (or "byte offset N") of an error message "FILE: POINTER: message".
std::string pointerOf(const std::string& message, const std::string& file)
{
    std::string rest = message.rfind(file + ": ", 0) == 0 ? message.substr(file.size() + 2) : message;
    return rest.substr(0, rest.find(": "));
}

// Expected pointers: the "loader:" line of samples/invalid, or the first line of a schema example.
std::string expectedPointer(const fs::path& expected, const std::string& file)
{
    std::ifstream in(expected);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        if (line.rfind("loader: ", 0) == 0) return pointerOf(line.substr(8), file);
        if (line.rfind("validate: ", 0) == 0) continue;
        return pointerOf(line, file);
    }
    return "";
}

void expectRefusal(const std::string& path, const std::string& wantPointer, const std::string& what)
{
    try {
        if (path.size() > 5 && path.compare(path.size() - 5, 5, ".json") == 0) burnish::scene::validateExtensionJsonFile(path);
        else burnish::scene::loadGltf(path);
        report(false, what + ": loaded, expected a refusal");
    } catch (const LoadError& e) {
        std::string got = pointerOf(e.what(), path);
        bool ok = wantPointer.empty() || got == wantPointer;
        report(ok, what + ": refused at " + got + (ok ? "" : " (expected " + wantPointer + "): " + e.what()));
    }
}

void write(const fs::path& p, const std::string& text)
{
    std::ofstream out(p, std::ios::binary);
    out << text;
}

std::string gltfWith(const std::string& extra)
{
    return "{\"asset\":{\"version\":\"2.0\"}," + extra + "}";
}

void hostile(const fs::path& tmp)
{
    fs::create_directories(tmp / "inner");
    // A PNG whose IHDR claims 60000 × 60000 pixels (13 GB of RGBA16): refused from the header.
    std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\xea\x60\0\0\xea\x60\x08\x06\0\0\0\0\0\0\0", 33);
    write(tmp / "inner" / "huge.png", png);
    write(tmp / "inner" / "huge.gltf", gltfWith("\"images\":[{\"uri\":\"huge.png\"}],\"textures\":[{\"source\":0}]"));
    expectRefusal((tmp / "inner" / "huge.gltf").string(), "", "hostile: image header claims 60000 × 60000");
    // A node that is its own descendant.
    write(tmp / "inner" / "cycle.gltf", gltfWith("\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"children\":[1]},{\"children\":[0]}]"));
    expectRefusal((tmp / "inner" / "cycle.gltf").string(), "", "hostile: node cycle");
    // An accessor of 1e6 VEC3 floats in a 12-byte buffer.
    write(tmp / "inner" / "overrun.gltf",
          gltfWith("\"buffers\":[{\"byteLength\":12,\"uri\":\"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA\"}],"
                   "\"bufferViews\":[{\"buffer\":0,\"byteLength\":12}],"
                   "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":1000000,\"type\":\"VEC3\"}],"
                   "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                   "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]"));
    expectRefusal((tmp / "inner" / "overrun.gltf").string(), "", "hostile: accessor past the end of its buffer");
    // A GLB whose JSON chunk length runs past the file.
    std::string glb("glTF\x02\0\0\0\x1c\0\0\0\xff\xff\0\0JSON{}      ", 28);   // 28 bytes, as declared
    write(tmp / "inner" / "chunk.glb", glb);
    expectRefusal((tmp / "inner" / "chunk.glb").string(), "byte offset 20", "hostile: GLB chunk longer than the file");
    // A relative URI that resolves outside the folder through a symlink.
    write(tmp / "outside.bin", std::string(12, '\0'));
    std::error_code ec;
    fs::remove(tmp / "inner" / "link", ec);
    fs::create_directory_symlink(tmp, tmp / "inner" / "link", ec);
    if (!ec) {
        write(tmp / "inner" / "symlink.gltf", gltfWith("\"buffers\":[{\"byteLength\":12,\"uri\":\"link/outside.bin\"}]"));
        expectRefusal((tmp / "inner" / "symlink.gltf").string(), "", "hostile: URI through a symlink out of the folder");
    }
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: test_loader REPO_ROOT\n");
        return 2;
    }
    fs::path root = fs::path(argv[1]).lexically_normal();
    fs::current_path(root);   // messages name files repository-relative, as the expected files do
    root = ".";
    for (const fs::path& p : files("samples", {".gltf", ".glb"})) {
        try {
            burnish::scene::Scene s = burnish::scene::loadGltf(p.string());
            report(!s.meshes.empty() && !s.cameras.empty(), "sample " + p.string() + ": loads (" + std::to_string(s.meshes.size()) + " primitives)");
        } catch (const LoadError& e) {
            report(false, "sample " + p.string() + ": " + e.what());
        }
    }
    for (const char* folder : {"samples/invalid", "schema/examples/invalid"}) {
        for (const fs::path& p : files(folder, {".gltf", ".glb", ".json"})) {
            fs::path expected = p;
            expected.replace_extension(".expected.txt");
            std::string want = fs::exists(expected) ? expectedPointer(expected, p.string()) : "";
            // A NaN or Infinity literal is not JSON: the JSON parser refuses it with a line and column, not a pointer.
            std::ifstream in(p);
            std::stringstream text;
            text << in.rdbuf();
            bool literal = text.str().find("NaN") != std::string::npos || text.str().find("Infinity") != std::string::npos;
            expectRefusal(p.string(), literal ? "JSON" : want, "invalid " + p.string());
        }
    }
    for (const fs::path& p : files("schema/examples/valid", {".json"})) {
        fs::path expected = p;
        expected.replace_extension(".expected.txt");
        try {
            std::vector<std::string> warnings = burnish::scene::validateExtensionJsonFile(p.string());
            size_t want = 0;
            if (fs::exists(expected)) {
                std::ifstream in(expected);
                std::string line;
                while (std::getline(in, line))
                    if (!line.empty() && line[0] != '#') ++want;
            }
            report(warnings.size() == want, "valid " + p.string() + ": passes with " + std::to_string(warnings.size()) + " warning(s), expected " + std::to_string(want));
        } catch (const LoadError& e) {
            report(false, "valid " + p.string() + ": " + e.what());
        }
    }
    fs::path tmp = fs::temp_directory_path() / ("burnish-cpp-hostile-" + std::to_string(::getpid()));
    hostile(tmp);
    std::error_code ec;
    fs::remove_all(tmp, ec);
    std::printf("%d checks, %d failed\n", g_checks, g_failures);
    return g_failures == 0 ? 0 : 1;
}
