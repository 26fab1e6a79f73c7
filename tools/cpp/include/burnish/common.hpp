// Small vector types and constants shared by the burnish math headers (std only, C++17).
// Every header in this folder is templated on the scalar type T (float or double); the
// numpy reference model (conformance/model) is the float64 definition they are checked
// against (spec §6.1).
#pragma once

#include <cmath>

namespace burnish {

template <typename T> constexpr T kPi = T(3.141592653589793238462643383279502884L);
template <typename T> constexpr T kTwoPi = T(6.283185307179586476925286766559005768L);

template <typename T>
struct Vec2 {
    T x{}, y{};
    constexpr Vec2() = default;
    constexpr Vec2(T x_, T y_) : x(x_), y(y_) {}
    template <typename U> constexpr explicit Vec2(const Vec2<U>& o) : x(T(o.x)), y(T(o.y)) {}
};

template <typename T>
struct Vec3 {
    T x{}, y{}, z{};
    constexpr Vec3() = default;
    constexpr Vec3(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
    template <typename U> constexpr explicit Vec3(const Vec3<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}
    constexpr Vec2<T> xy() const { return {x, y}; }
};

template <typename T> constexpr Vec2<T> operator+(Vec2<T> a, Vec2<T> b) { return {a.x + b.x, a.y + b.y}; }
template <typename T> constexpr Vec2<T> operator-(Vec2<T> a, Vec2<T> b) { return {a.x - b.x, a.y - b.y}; }
template <typename T> constexpr Vec2<T> operator-(Vec2<T> a) { return {-a.x, -a.y}; }
template <typename T> constexpr Vec2<T> operator*(T s, Vec2<T> a) { return {s * a.x, s * a.y}; }
template <typename T> constexpr Vec2<T> operator*(Vec2<T> a, T s) { return {s * a.x, s * a.y}; }
template <typename T> constexpr T dot(Vec2<T> a, Vec2<T> b) { return a.x * b.x + a.y * b.y; }
template <typename T> inline T length(Vec2<T> a) { return std::sqrt(dot(a, a)); }

template <typename T> constexpr Vec3<T> operator+(Vec3<T> a, Vec3<T> b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <typename T> constexpr Vec3<T> operator-(Vec3<T> a, Vec3<T> b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <typename T> constexpr Vec3<T> operator-(Vec3<T> a) { return {-a.x, -a.y, -a.z}; }
template <typename T> constexpr Vec3<T> operator*(T s, Vec3<T> a) { return {s * a.x, s * a.y, s * a.z}; }
template <typename T> constexpr Vec3<T> operator*(Vec3<T> a, T s) { return {s * a.x, s * a.y, s * a.z}; }
template <typename T> constexpr Vec3<T> operator*(Vec3<T> a, Vec3<T> b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
template <typename T> constexpr T dot(Vec3<T> a, Vec3<T> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <typename T> constexpr Vec3<T> cross(Vec3<T> a, Vec3<T> b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T> inline T length(Vec3<T> a) { return std::sqrt(dot(a, a)); }
template <typename T> inline Vec3<T> normalize(Vec3<T> a)
{
    T len = length(a);
    return len > T(0) ? a * (T(1) / len) : a;   // a zero vector stays zero instead of NaN
}

// R(β) p, the counter-clockwise rotation of spec §3 (conventions), given by cos β and sin β.
template <typename T> constexpr Vec2<T> rotate(Vec2<T> p, T c, T s) { return {c * p.x - s * p.y, s * p.x + c * p.y}; }

template <typename T> inline bool isFinite(Vec2<T> a) { return std::isfinite(a.x) && std::isfinite(a.y); }
template <typename T> inline bool isFinite(Vec3<T> a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

}  // namespace burnish
