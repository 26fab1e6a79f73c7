#include "environment.hpp"

#include <tinyexr.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace burnish::render {

namespace {
constexpr double kPi = 3.141592653589793;
// Rec. 709 luminance weights, for the sampling weights only.
constexpr double kLuminance[3] = {0.2126, 0.7152, 0.0722};
constexpr int kMaxWidth = 16384;        // as burnish.scene.environment
}  // namespace

Environment::Environment(const std::string& path, double rotationRadians, double intensity)
    : cos_(std::cos(rotationRadians)), sin_(std::sin(rotationRadians)), intensity_(intensity)
{
    float* rgba = nullptr;
    const char* err = nullptr;
    if (LoadEXR(&rgba, &width_, &height_, path.c_str(), &err) != TINYEXR_SUCCESS) {
        std::string message = path + ": cannot read the environment: " + (err ? err : "unknown error");
        if (err) FreeEXRErrorMessage(err);
        throw std::runtime_error(message);
    }
    if (width_ <= 0 || height_ <= 0 || width_ > kMaxWidth || std::abs(width_ - 2 * height_) > 1) {
        free(rgba);
        throw std::runtime_error(path + ": is " + std::to_string(width_) + " × " + std::to_string(height_) +
                                 " pixels; an equirectangular environment is 2:1");
    }
    size_t texels = size_t(width_) * size_t(height_);
    rgb_.resize(texels * 3);
    for (size_t i = 0; i < texels; ++i) {
        for (int c = 0; c < 3; ++c) {
            float v = rgba[4 * i + size_t(c)];
            if (!std::isfinite(v)) {
                free(rgba);
                throw std::runtime_error(path + ": texel " + std::to_string(i) + " is not finite");
            }
            rgb_[3 * i + size_t(c)] = std::max(v, 0.0f);   // negative ringing → 0, as burnish's loader
        }
    }
    free(rgba);
    // Sampling weights: luminance × the texel's solid angle (cos θ_top − cos θ_bottom) 2π / W.
    texelProbability_.resize(texels);
    columnCdf_.resize(texels);
    rowWeight_.assign(size_t(height_), 0.0);
    rowCdf_.assign(size_t(height_), 0.0);
    for (int j = 0; j < height_; ++j) {
        double omega = (std::cos(kPi * j / height_) - std::cos(kPi * (j + 1) / height_)) * 2.0 * kPi / width_;
        double row = 0.0;
        for (int i = 0; i < width_; ++i) {
            const float* p = &rgb_[(size_t(j) * size_t(width_) + size_t(i)) * 3];
            double w = (kLuminance[0] * p[0] + kLuminance[1] * p[1] + kLuminance[2] * p[2]) * omega;
            texelProbability_[size_t(j) * size_t(width_) + size_t(i)] = w;
            row += w;
            columnCdf_[size_t(j) * size_t(width_) + size_t(i)] = row;
        }
        rowWeight_[size_t(j)] = row;
        total_ += row;
        rowCdf_[size_t(j)] = total_;
    }
    if (!(total_ > 0.0) || !std::isfinite(total_)) {
        total_ = 0.0;
        return;
    }
    for (double& p : texelProbability_) p /= total_;
}

Vec3d Environment::toMap(Vec3d d) const
{
    // e = R_y(−rotation) d
    return {cos_ * d.x - sin_ * d.z, d.y, sin_ * d.x + cos_ * d.z};
}

Vec3d Environment::toWorld(Vec3d e) const
{
    // d = R_y(rotation) e
    return {cos_ * e.x + sin_ * e.z, e.y, -sin_ * e.x + cos_ * e.z};
}

Vec3d Environment::radiance(Vec3d direction) const
{
    Vec3d e = toMap(normalize(direction));
    double u = 0.5 + std::atan2(e.x, -e.z) / (2.0 * kPi);
    double v = std::acos(std::clamp(e.y, -1.0, 1.0)) / kPi;
    double x = u * width_ - 0.5, y = v * height_ - 0.5;
    double fx = std::floor(x), fy = std::floor(y);
    double ax = x - fx, ay = y - fy;
    Vec3d out{};
    for (int dy = 0; dy < 2; ++dy) {
        int j = std::clamp(int(fy) + dy, 0, height_ - 1);
        for (int dx = 0; dx < 2; ++dx) {
            int i = ((int(fx) + dx) % width_ + width_) % width_;
            double w = (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay);
            const float* p = &rgb_[(size_t(j) * size_t(width_) + size_t(i)) * 3];
            out = out + Vec3d{p[0], p[1], p[2]} * w;
        }
    }
    return out * intensity_;
}

bool Environment::sample(double u1, double u2, Vec3d& direction, double& pdfOut) const
{
    if (!(total_ > 0.0)) return false;
    double target = u1 * total_;
    size_t j = size_t(std::upper_bound(rowCdf_.begin(), rowCdf_.end(), target) - rowCdf_.begin());
    j = std::min(j, size_t(height_ - 1));
    while (j > 0 && rowWeight_[j] == 0.0) --j;
    double before = j > 0 ? rowCdf_[j - 1] : 0.0;
    double within = std::clamp((target - before) / rowWeight_[j], 0.0, 1.0);   // reuse u1's leftover
    const double* row = &columnCdf_[j * size_t(width_)];
    double t2 = u2 * rowWeight_[j];
    size_t i = size_t(std::upper_bound(row, row + width_, t2) - row);
    i = std::min(i, size_t(width_ - 1));
    while (i > 0 && texelProbability_[j * size_t(width_) + i] == 0.0) --i;
    double rowBefore = i > 0 ? row[i - 1] : 0.0;
    double w = texelProbability_[j * size_t(width_) + i] * total_;
    double within2 = w > 0 ? std::clamp((t2 - rowBefore) / w, 0.0, 1.0) : 0.5;
    // uniform in cos θ and φ inside the texel
    double cosTop = std::cos(kPi * double(j) / height_), cosBottom = std::cos(kPi * double(j + 1) / height_);
    double cosTheta = cosTop + (cosBottom - cosTop) * within;
    double uu = (double(i) + within2) / width_;
    double phi = 2.0 * kPi * (uu - 0.5);
    double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
    // u = 0.5 + atan2(e.x, −e.z)/2π: e.x = sin θ sin φ, −e.z = sin θ cos φ
    Vec3d e{sinTheta * std::sin(phi), cosTheta, -sinTheta * std::cos(phi)};
    direction = toWorld(e);
    double omega = (cosTop - cosBottom) * 2.0 * kPi / width_;
    pdfOut = texelProbability_[j * size_t(width_) + i] / omega;
    return pdfOut > 0.0;
}

double Environment::pdf(Vec3d direction) const
{
    if (!(total_ > 0.0)) return 0.0;
    Vec3d e = toMap(normalize(direction));
    double u = 0.5 + std::atan2(e.x, -e.z) / (2.0 * kPi);
    double v = std::acos(std::clamp(e.y, -1.0, 1.0)) / kPi;
    int i = std::clamp(int(std::floor(u * width_)), 0, width_ - 1);
    int j = std::clamp(int(std::floor(v * height_)), 0, height_ - 1);
    double omega = (std::cos(kPi * j / height_) - std::cos(kPi * (j + 1) / height_)) * 2.0 * kPi / width_;
    return texelProbability_[size_t(j) * size_t(width_) + size_t(i)] / omega;
}

}  // namespace burnish::render
