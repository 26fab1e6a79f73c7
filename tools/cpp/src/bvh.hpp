// World-space triangles and a bounding volume hierarchy for closest-hit ray casting (double).
// Back faces (geometric normal cross(p1 − p0, p2 − p0) along the ray) of single-sided materials
// are skipped, as a rasterizer culls them; equal distances go to the lower triangle index so
// that the hit never depends on traversal order.
#pragma once

#include "scene.hpp"

#include <cstdint>
#include <vector>

namespace burnish::render {

using scene::Vec3d;

struct Hit {
    bool hit = false;
    double t = 0.0;
    uint32_t triangle = 0;              // index into Geometry::triangles
    double b1 = 0.0, b2 = 0.0;          // barycentrics of corners 1 and 2
};

struct Triangle {
    Vec3d p0, e1, e2;                   // corner 0 and the two edges
    uint32_t mesh = 0, first = 0;       // mesh index and index of the triangle's first corner in mesh.indices
    bool cull = false;                  // single-sided material
};

class Geometry {
public:
    explicit Geometry(const scene::Scene& scene);
    Hit intersect(Vec3d origin, Vec3d direction, double tMin, double tMax) const;
    const std::vector<Triangle>& triangles() const { return triangles_; }

private:
    struct Node {
        Vec3d lo, hi;
        uint32_t left = 0, count = 0;   // leaf: first triangle and count; inner: left child (right = left + 1), count 0
    };
    void build(uint32_t node, uint32_t begin, uint32_t end, std::vector<Vec3d>& centroids, int depth);
    std::vector<Triangle> triangles_;
    std::vector<Node> nodes_;
};

}  // namespace burnish::render
