// burnish-cpp-load: loads glTF assets (and bare extension JSON) with the C++ loader and reports.
// Exit 0: every file loaded; 1: a file was refused (its error printed); 2: usage.
//   burnish-cpp-load samples/*.gltf samples/*.glb
//   burnish-cpp-load --expect-refusal samples/invalid/*.gltf schema/examples/invalid/*.json

#include "gltf_loader.hpp"

#include <cstdio>
#include <cstring>
#include <string>

int main(int argc, char** argv)
{
    bool expectRefusal = false;
    int files = 0, unexpected = 0;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--expect-refusal") == 0) {
            expectRefusal = true;
            continue;
        }
        if (std::strcmp(argv[i], "--help") == 0) {
            std::printf("usage: burnish-cpp-load [--expect-refusal] FILE...\n"
                        "  burnish-cpp-load samples/*.gltf samples/*.glb\n"
                        "  burnish-cpp-load --expect-refusal samples/invalid/*.gltf schema/examples/invalid/*.json\n");
            return 0;
        }
        std::string path = argv[i];
        ++files;
        try {
            bool bare = path.size() > 5 && path.compare(path.size() - 5, 5, ".json") == 0;
            std::vector<std::string> warnings;
            size_t meshes = 0, lights = 0, cameras = 0;
            if (bare) {
                warnings = burnish::scene::validateExtensionJsonFile(path);
            } else {
                burnish::scene::Scene scene = burnish::scene::loadGltf(path);
                warnings = scene.warnings;
                meshes = scene.meshes.size();
                lights = scene.lights.size();
                cameras = scene.cameras.size();
            }
            for (const std::string& w : warnings) std::printf("%s\n", w.c_str());
            std::printf("%s: loaded (%zu primitives, %zu cameras, %zu lights)\n", path.c_str(), meshes, cameras, lights);
            if (expectRefusal) ++unexpected;
        } catch (const burnish::scene::LoadError& e) {
            std::printf("%s\n", e.what());
            if (!expectRefusal) ++unexpected;
        }
    }
    if (files == 0) {
        std::fprintf(stderr, "usage: burnish-cpp-load [--expect-refusal] FILE...\n");
        return 2;
    }
    return unexpected == 0 ? 0 : 1;
}
