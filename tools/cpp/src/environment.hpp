// Equirectangular environment lighting as burnish maps it ("burnish-latlong"): a world direction
// d is looked up at e = R_y(−rotation) d, u = 0.5 + atan2(e.x, −e.z) / 2π, v = acos(e.y) / π
// (row 0 the zenith); radiance is the bilinear lookup of the texels (centres at (i + ½)/W,
// (j + ½)/H; u wraps, v clamps) times the intensity. Sampling: texels drawn ∝ luminance × solid
// angle, uniform in φ and cos θ inside the texel.
#pragma once

#include "scene.hpp"

#include <string>
#include <vector>

namespace burnish::render {

using scene::Vec3d;

class Environment {
public:
    // Throws std::runtime_error naming the file when it cannot be read or is not 2:1.
    Environment(const std::string& path, double rotationRadians, double intensity);

    Vec3d radiance(Vec3d direction) const;
    // Draws a direction with density pdf (per solid angle); false when the map is black.
    bool sample(double u1, double u2, Vec3d& direction, double& pdf) const;
    double pdf(Vec3d direction) const;
    bool canSample() const { return total_ > 0.0; }

private:
    Vec3d toMap(Vec3d d) const;
    Vec3d toWorld(Vec3d e) const;
    int width_ = 0, height_ = 0;
    std::vector<float> rgb_;
    double cos_ = 1.0, sin_ = 0.0, intensity_ = 1.0, total_ = 0.0;
    std::vector<double> rowCdf_, rowWeight_;          // marginal over rows
    std::vector<double> columnCdf_;                   // per row, conditional over columns (H × W)
    std::vector<double> texelProbability_;
};

}  // namespace burnish::render
