// glTF loading, the model's node hierarchy: node transforms, mesh primitives (positions, normals,
// tangents, texture coordinates, with the extension's NORMAL/TANGENT/TEXCOORD needs), cameras and
// KHR_lights_punctual lights.

#include "gltf_internal.hpp"
#include "material_values.hpp"

#include <tiny_gltf.h>

#include <cmath>
#include <set>

namespace burnish::scene {

namespace {

using Mat3 = std::array<double, 9>;   // column-major

Mat4 multiply(const Mat4& a, const Mat4& b)
{
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[k * 4 + rr] * b[c * 4 + k];
            r[c * 4 + rr] = s;
        }
    return r;
}

Mat4 nodeMatrix(const tinygltf::Node& node, const std::string& pointer)
{
    for (double x : node.matrix)
        if (!std::isfinite(x)) throw LoadError(pointer + "/matrix: not finite");
    if (node.matrix.size() == 16) {
        Mat4 m;
        std::copy(node.matrix.begin(), node.matrix.end(), m.begin());
        return m;
    }
    double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
    if (node.translation.size() == 3) std::copy(node.translation.begin(), node.translation.end(), t);
    if (node.rotation.size() == 4) std::copy(node.rotation.begin(), node.rotation.end(), q);
    if (node.scale.size() == 3) std::copy(node.scale.begin(), node.scale.end(), s);
    double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0) for (double& c : q) c /= n;   // glTF readers normalize the quaternion
    double x = q[0], y = q[1], z = q[2], w = q[3];
    Mat4 m{1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
           2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
           2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
           t[0], t[1], t[2], 1};
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) m[c * 4 + r] *= s[c];
    return m;
}

Vec3d transformPoint(const Mat4& m, Vec3d p)
{
    return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
            m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

Vec3d transformVector(const Mat4& m, Vec3d v)
{
    return {m[0] * v.x + m[4] * v.y + m[8] * v.z, m[1] * v.x + m[5] * v.y + m[9] * v.z, m[2] * v.x + m[6] * v.y + m[10] * v.z};
}

// The inverse transpose of the upper 3×3, for normals (column-major), and its determinant.
Mat3 normalMatrix(const Mat4& m, double& det)
{
    double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6], i = m[10];
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    // The cofactor matrix C = det · (M⁻¹)ᵀ, listed row by row transposed, i.e. column by column;
    // divided by the sign of det so that a mirror keeps normals pointing out (length does not
    // matter: normals are normalized after the transform).
    double sign = det < 0 ? -1.0 : 1.0;
    Mat3 cof{e * i - f * h, -(b * i - c * h), b * f - c * e, -(d * i - f * g), a * i - c * g, -(a * f - c * d),
             d * h - e * g, -(a * h - b * g), a * e - b * d};
    // cof[k] holds Cᵀ row-major = C column-major: the element of row r, column c is cof[c * 3 + r].
    for (double& x : cof) x *= sign;
    return cof;
}

void addPrimitive(const tinygltf::Model& model, size_t meshIndex, size_t primIndex, const Mat4& world, Scene& scene)
{
    const tinygltf::Primitive& prim = model.meshes[meshIndex].primitives[primIndex];
    std::string p = "/meshes/" + std::to_string(meshIndex) + "/primitives/" + std::to_string(primIndex);
    if (prim.mode != TINYGLTF_MODE_TRIANGLES) {
        scene.warnings.push_back(p + "/mode: only triangles are rendered (the extension does not apply to points and lines)");
        return;
    }
    if (prim.material >= 0 && size_t(prim.material) >= model.materials.size()) {
        throw LoadError(p + "/material: " + std::to_string(prim.material) + " is not a material index");
    }
    const Material* material = prim.material >= 0 ? &scene.materials[size_t(prim.material)] : nullptr;
    bool usesExtension = material && material->extension;
    auto attr = [&](const char* name) {
        auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
    };
    if (attr("POSITION") < 0) throw LoadError(p + "/attributes: missing POSITION");
    for (const char* needed : {"NORMAL", "TANGENT"}) {
        if (usesExtension && attr(needed) < 0) {
            throw LoadError(p + "/attributes: missing " + std::string(needed) + " (material " + std::to_string(prim.material) +
                            " uses " + kExtension + ", which needs NORMAL and TANGENT)");
        }
    }
    Mesh mesh;
    mesh.material = prim.material;
    mesh.pointer = p;
    size_t n = 0;
    std::vector<double> pos = readAccessor(model, attr("POSITION"), p + "/attributes/POSITION", 3, n);
    size_t vertexCount = n;
    if (prim.indices >= 0) {
        size_t ic = 0;
        std::vector<double> idx = readAccessor(model, prim.indices, p + "/indices", 1, ic);
        for (size_t i = 0; i + 2 < ic; i += 3) {
            for (size_t k = 0; k < 3; ++k) {
                if (idx[i + k] >= double(vertexCount)) {
                    throw LoadError(p + "/indices: index " + std::to_string(size_t(idx[i + k])) + " is not below the vertex count " +
                                    std::to_string(vertexCount));
                }
                mesh.indices.push_back(uint32_t(idx[i + k]));
            }
        }
    } else {
        for (size_t i = 0; i + 2 < vertexCount; i += 3)
            for (size_t k = 0; k < 3; ++k) mesh.indices.push_back(uint32_t(i + k));
    }
    double det = 0;
    Mat3 nm = normalMatrix(world, det);
    for (size_t v = 0; v < vertexCount; ++v) mesh.positions.push_back(transformPoint(world, {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]}));
    if (attr("NORMAL") >= 0) {
        std::vector<double> nrm = readAccessor(model, attr("NORMAL"), p + "/attributes/NORMAL", 3, n);
        if (n != vertexCount) throw LoadError(p + "/attributes/NORMAL: count differs from POSITION");
        for (size_t v = 0; v < n; ++v) {
            Vec3d a{nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]};
            mesh.normals.push_back(normalize(Vec3d{nm[0] * a.x + nm[3] * a.y + nm[6] * a.z, nm[1] * a.x + nm[4] * a.y + nm[7] * a.z,
                                                   nm[2] * a.x + nm[5] * a.y + nm[8] * a.z}));
        }
    }
    if (attr("TANGENT") >= 0) {
        std::vector<double> tan = readAccessor(model, attr("TANGENT"), p + "/attributes/TANGENT", 4, n);
        if (n != vertexCount) throw LoadError(p + "/attributes/TANGENT: count differs from POSITION");
        // A mirroring transform (det < 0) flips the bitangent that cross(N, T) gives in world
        // space, so the sign w is multiplied by the sign of the determinant.
        double mirror = det < 0 ? -1.0 : 1.0;
        for (size_t v = 0; v < n; ++v) {
            Vec3d t = normalize(transformVector(world, {tan[4 * v], tan[4 * v + 1], tan[4 * v + 2]}));
            mesh.tangents.push_back({t.x, t.y, t.z, (tan[4 * v + 3] < 0 ? -1.0 : 1.0) * mirror});
        }
    }
    for (int set = 0;; ++set) {
        int a = attr(("TEXCOORD_" + std::to_string(set)).c_str());
        if (a < 0) break;
        std::vector<double> uv = readAccessor(model, a, p + "/attributes/TEXCOORD_" + std::to_string(set), 2, n);
        if (n != vertexCount) throw LoadError(p + "/attributes/TEXCOORD_" + std::to_string(set) + ": count differs from POSITION");
        std::vector<std::array<double, 2>> coords(n);
        for (size_t v = 0; v < n; ++v) coords[v] = {uv[2 * v], uv[2 * v + 1]};
        mesh.texcoords.push_back(std::move(coords));
    }
    if (usesExtension && material->extension->scratch) {
        int set = material->extension->scratch.texCoord;
        if (set >= int(mesh.texcoords.size())) {
            throw LoadError(p + "/attributes: missing TEXCOORD_" + std::to_string(set) + " (material " + std::to_string(prim.material) +
                            " reads its scratchTexture from it)");
        }
    }
    if (det < 0) {   // a mirroring node: glTF flips the winding so that front faces stay front
        for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) std::swap(mesh.indices[i + 1], mesh.indices[i + 2]);
    }
    scene.meshes.push_back(std::move(mesh));
}

}  // namespace

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

void visitNode(const tinygltf::Model& model, int index, const Mat4& parent, Scene& scene, std::set<int>& path, int depth)
{
    std::string p = "/nodes/" + std::to_string(index);
    if (index < 0 || size_t(index) >= model.nodes.size()) throw LoadError(p + ": not a node index");
    if (path.count(index)) throw LoadError(p + "/children: the node hierarchy has a cycle");
    if (depth > kMaxNodeDepth) throw LoadError(p + ": nodes nested deeper than " + std::to_string(kMaxNodeDepth));
    path.insert(index);
    const tinygltf::Node& node = model.nodes[size_t(index)];
    Mat4 world = multiply(parent, nodeMatrix(node, p));
    if (node.mesh >= 0) {
        if (size_t(node.mesh) >= model.meshes.size()) throw LoadError(p + "/mesh: not a mesh index");
        for (size_t j = 0; j < model.meshes[size_t(node.mesh)].primitives.size(); ++j) addPrimitive(model, size_t(node.mesh), j, world, scene);
    }
    if (node.camera >= 0) {
        if (size_t(node.camera) >= model.cameras.size()) throw LoadError(p + "/camera: not a camera index");
        const tinygltf::Camera& c = model.cameras[size_t(node.camera)];
        Camera cam;
        cam.node = index;
        cam.world = world;
        cam.orthographic = c.type == "orthographic";
        if (cam.orthographic) {
            cam.xmag = c.orthographic.xmag;
            cam.ymag = c.orthographic.ymag;
            cam.znear = c.orthographic.znear;
            cam.zfar = c.orthographic.zfar;
        } else {
            cam.yfov = c.perspective.yfov;
            cam.aspect = c.perspective.aspectRatio;
            cam.znear = c.perspective.znear;
            cam.zfar = c.perspective.zfar;
        }
        scene.cameras.push_back(cam);
    }
    auto lightExt = node.extensions.find("KHR_lights_punctual");
    if (lightExt != node.extensions.end() && lightExt->second.Has("light")) {
        int li = integer(lightExt->second.Get("light"), p + "/extensions/KHR_lights_punctual/light", 0);
        if (size_t(li) >= model.lights.size()) throw LoadError(p + "/extensions/KHR_lights_punctual/light: not a light index");
        const tinygltf::Light& l = model.lights[size_t(li)];
        Light out;
        std::string lp = "/extensions/KHR_lights_punctual/lights/" + std::to_string(li);
        if (l.type == "directional") out.type = Light::Type::Directional;
        else if (l.type == "spot") out.type = Light::Type::Spot;
        else if (l.type == "point") out.type = Light::Type::Point;
        else throw LoadError(lp + "/type: \"" + l.type + "\" is not one of the allowed values (allowed: \"directional\", \"point\", \"spot\")");
        out.position = transformPoint(world, {0, 0, 0});
        out.direction = normalize(transformVector(world, {0, 0, -1}));
        if (l.color.size() == 3) std::copy(l.color.begin(), l.color.end(), out.color);
        out.intensity = l.intensity;
        out.range = l.range;
        out.innerCone = l.spot.innerConeAngle;
        out.outerCone = l.spot.outerConeAngle;
        scene.lights.push_back(out);
    }
    for (int child : node.children) visitNode(model, child, world, scene, path, depth + 1);
    path.erase(index);
}

}  // namespace burnish::scene
