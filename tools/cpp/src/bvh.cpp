#include "bvh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace burnish::render {

namespace {
constexpr uint32_t kLeafSize = 4;       // triangles per leaf
constexpr int kMaxDepth = 64;           // median splits: 2^64 leaves would be needed to reach it
// Barycentric slack of the inside test: a ray through a shared edge must hit at least one of its
// two triangles despite rounding (no cracks at stratum centres that fall on a quad's diagonal).
constexpr double kEdgeSlack = 1e-12;

Vec3d vmin(Vec3d a, Vec3d b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
Vec3d vmax(Vec3d a, Vec3d b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
double axis(Vec3d v, int a) { return a == 0 ? v.x : a == 1 ? v.y : v.z; }
uint64_t order(const Triangle& t) { return (uint64_t(t.mesh) << 32) | t.first; }
}  // namespace

Geometry::Geometry(const scene::Scene& scene)
{
    std::vector<Vec3d> centroids;
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        const scene::Mesh& mesh = scene.meshes[m];
        bool doubleSided = mesh.material >= 0 && scene.materials[size_t(mesh.material)].doubleSided;
        for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
            Vec3d a = mesh.positions[mesh.indices[i]], b = mesh.positions[mesh.indices[i + 1]], c = mesh.positions[mesh.indices[i + 2]];
            triangles_.push_back({a, b - a, c - a, uint32_t(m), uint32_t(i), !doubleSided});
            centroids.push_back((a + b + c) * (1.0 / 3.0));
        }
    }
    nodes_.reserve(2 * triangles_.size() / kLeafSize + 2);
    nodes_.push_back({});
    if (!triangles_.empty()) build(0, 0, uint32_t(triangles_.size()), centroids, 0);
}

void Geometry::build(uint32_t node, uint32_t begin, uint32_t end, std::vector<Vec3d>& centroids, int depth)
{
    double inf = std::numeric_limits<double>::infinity();
    Vec3d lo{inf, inf, inf}, hi{-inf, -inf, -inf}, clo = lo, chi = hi;
    for (uint32_t i = begin; i < end; ++i) {
        const Triangle& t = triangles_[i];
        Vec3d b = t.p0 + t.e1, c = t.p0 + t.e2;
        lo = vmin(lo, vmin(t.p0, vmin(b, c)));
        hi = vmax(hi, vmax(t.p0, vmax(b, c)));
        clo = vmin(clo, centroids[i]);
        chi = vmax(chi, centroids[i]);
    }
    nodes_[node].lo = lo;
    nodes_[node].hi = hi;
    if (end - begin <= kLeafSize || depth >= kMaxDepth) {
        nodes_[node].left = begin;
        nodes_[node].count = end - begin;
        return;
    }
    Vec3d extent = chi - clo;
    int a = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    uint32_t mid = begin + (end - begin) / 2;
    std::vector<uint32_t> order(end - begin);
    std::iota(order.begin(), order.end(), begin);
    std::nth_element(order.begin(), order.begin() + (mid - begin), order.end(), [&](uint32_t x, uint32_t y) {
        double cx = axis(centroids[x], a), cy = axis(centroids[y], a);
        return cx < cy || (cx == cy && x < y);
    });
    std::vector<Triangle> tris;
    std::vector<Vec3d> cents;
    for (uint32_t i : order) {
        tris.push_back(triangles_[i]);
        cents.push_back(centroids[i]);
    }
    std::copy(tris.begin(), tris.end(), triangles_.begin() + begin);
    std::copy(cents.begin(), cents.end(), centroids.begin() + begin);
    uint32_t left = uint32_t(nodes_.size());
    nodes_.push_back({});
    nodes_.push_back({});
    nodes_[node].left = left;
    nodes_[node].count = 0;
    build(left, begin, mid, centroids, depth + 1);
    build(left + 1, mid, end, centroids, depth + 1);
}

Hit Geometry::intersect(Vec3d origin, Vec3d direction, double tMin, double tMax) const
{
    Hit best;
    if (triangles_.empty()) return best;
    double bestT = tMax;
    Vec3d inv{1.0 / direction.x, 1.0 / direction.y, 1.0 / direction.z};
    auto boxEntry = [&](const Node& n) {
        double t0 = tMin, t1 = bestT;
        for (int a = 0; a < 3; ++a) {
            double o = axis(origin, a), iv = axis(inv, a);
            double ta = (axis(n.lo, a) - o) * iv, tb = (axis(n.hi, a) - o) * iv;
            if (std::isnan(ta) || std::isnan(tb)) {   // direction 0 on this axis and origin on a slab plane
                if (o < axis(n.lo, a) || o > axis(n.hi, a)) return std::numeric_limits<double>::infinity();
                continue;
            }
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
        }
        return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
    };
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& n = nodes_[stack[--top]];
        if (boxEntry(n) == std::numeric_limits<double>::infinity()) continue;
        if (n.count > 0) {
            for (uint32_t i = n.left; i < n.left + n.count; ++i) {
                const Triangle& tri = triangles_[i];
                Vec3d pvec = cross(direction, tri.e2);
                double det = dot(tri.e1, pvec);
                if (det == 0.0) continue;
                // det > 0: the ray runs against the geometric normal cross(e1, e2) (a front face)
                if (tri.cull && det < 0.0) continue;
                double invDet = 1.0 / det;
                Vec3d tvec = origin - tri.p0;
                double u = dot(tvec, pvec) * invDet;
                if (u < -kEdgeSlack || u > 1.0 + kEdgeSlack) continue;
                Vec3d qvec = cross(tvec, tri.e1);
                double v = dot(direction, qvec) * invDet;
                if (v < -kEdgeSlack || u + v > 1.0 + kEdgeSlack) continue;
                double t = dot(tri.e2, qvec) * invDet;
                if (t < tMin || t > bestT) continue;
                uint32_t id = i;
                if (t == bestT && best.hit && order(tri) >= order(triangles_[best.triangle])) continue;   // ties: lower index
                bestT = t;
                best = {true, t, id, u, v};
            }
        } else if (top + 2 <= 128) {
            const Node& l = nodes_[n.left];
            const Node& r = nodes_[n.left + 1];
            double tl = boxEntry(l), tr = boxEntry(r);
            // push the farther child first so that the nearer is visited first
            if (tl <= tr) {
                stack[top++] = n.left + 1;
                stack[top++] = n.left;
            } else {
                stack[top++] = n.left;
                stack[top++] = n.left + 1;
            }
        }
    }
    return best;
}

}  // namespace burnish::render
