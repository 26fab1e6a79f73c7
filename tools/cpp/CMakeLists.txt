# The C++ consumer of EXT_materials_scratched_anisotropy: the header-only math library
# (include/burnish, std only), a tinygltf loader, a CPU renderer of the conformance cases and
# their tests. Dependencies are Debian packages (scripts/dev.sh APT_PACKAGES): libtinygltf-dev,
# nlohmann-json3-dev, libstb-dev, libtinyexr-dev.
#   cmake -S tools/cpp -B build/cpp && cmake --build build/cpp -j2 && ctest --test-dir build/cpp
#   cmake -S tools/cpp -B build/cpp-asan -DBURNISH_SANITIZE=ON   (AddressSanitizer + UBSan)
cmake_minimum_required(VERSION 3.16)
project(burnish_cpp LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(BURNISH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
add_compile_options(-Wall -Wextra -Werror)
if(BURNISH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=address,undefined)
endif()

set(BURNISH_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "repository root (samples, vectors)")

find_package(nlohmann_json REQUIRED)
find_path(TINYGLTF_INCLUDE tiny_gltf.h REQUIRED)
find_library(TINYGLTF_LIB tinygltf REQUIRED)
find_path(STB_INCLUDE stb_image.h PATHS /usr/include/stb REQUIRED)
find_library(STB_LIB stb REQUIRED)
find_path(TINYEXR_INCLUDE tinyexr.h REQUIRED)
find_library(TINYEXR_LIB tinyexr REQUIRED)

# The math library: headers only, std only.
add_library(burnish_math INTERFACE)
target_include_directories(burnish_math INTERFACE include)

add_library(burnish_scene STATIC src/gltf_document.cpp src/gltf_materials.cpp src/gltf_nodes.cpp src/material_extension.cpp)
target_include_directories(burnish_scene PUBLIC src ${TINYGLTF_INCLUDE} ${STB_INCLUDE})
target_link_libraries(burnish_scene PUBLIC burnish_math nlohmann_json::nlohmann_json ${TINYGLTF_LIB} ${STB_LIB})

add_library(burnish_render STATIC src/bvh.cpp src/environment.cpp src/renderer.cpp)
target_include_directories(burnish_render PUBLIC src ${TINYEXR_INCLUDE})
target_link_libraries(burnish_render PUBLIC burnish_scene ${TINYEXR_LIB} pthread)

add_executable(burnish-cpp-load src/load_main.cpp)
target_link_libraries(burnish-cpp-load burnish_scene)

add_executable(burnish-cpp-render src/render_main.cpp)
target_link_libraries(burnish-cpp-render burnish_render)

add_executable(burnish-cpp-bench bench/bench_brdf.cpp)
target_link_libraries(burnish-cpp-bench burnish_math nlohmann_json::nlohmann_json)

add_executable(test_vectors tests/test_vectors.cpp tests/vectors_brdf.cpp tests/vectors_frames.cpp tests/vectors_lookups.cpp)
target_link_libraries(test_vectors burnish_math nlohmann_json::nlohmann_json)

add_executable(test_math tests/test_math.cpp)
target_link_libraries(test_math burnish_math)

add_executable(test_loader tests/test_loader.cpp)
target_link_libraries(test_loader burnish_scene)

enable_testing()
add_test(NAME vectors COMMAND test_vectors ${BURNISH_REPO_ROOT}/conformance/vectors/brdf.json)
add_test(NAME math COMMAND test_math)
add_test(NAME loader COMMAND test_loader ${BURNISH_REPO_ROOT})
# A benchmark, not a timed test: it prints evaluations per second and asserts nothing about speed.
add_test(NAME bench_brdf COMMAND burnish-cpp-bench --seconds 0.5 ${BURNISH_REPO_ROOT}/conformance/vectors/brdf.json)
set_tests_properties(bench_brdf PROPERTIES LABELS benchmark)
