// Camera rays: perspective, thin lens, shutter time.
#pragma once

#include <cryptomatte/render/math.h>
#include <cryptomatte/render/sampler.h>
#include <cryptomatte/render/scene.h>

namespace cryptomatte::render {

class CameraRays {
public:
    explicit CameraRays(const Camera& camera);

    // The ray through film position (x, y) in raster coordinates, from the lens position and
    // at the shutter time that `sample` picks. Its direction has a unit component along the
    // view axis, so for a pinhole t is the depth.
    Ray generate(const CameraSample& sample) const;

    double focal_length_mm() const noexcept { return focal_length_mm_; }
    double lens_radius() const noexcept { return lens_radius_; }  // metres
    double focus_distance() const noexcept { return focus_; }
    // Pixels per metre on a plane facing the camera at `depth`.
    double pixels_per_unit(double depth) const noexcept { return pixels_per_tan_ / depth; }

private:
    Vec3 position_, right_, up_, forward_;
    double tan_half_ = 0.0;
    double pixels_per_tan_ = 0.0;
    int width_ = 0;
    int height_ = 0;
    double focal_length_mm_ = 0.0;
    double lens_radius_ = 0.0;
    double focus_ = 0.0;
    double shutter_open_ = 0.0;
    double shutter_close_ = 1.0;
};

// Shirley's concentric map of the unit square onto the unit disc: area-preserving, so
// stratified lens samples stay stratified.
void concentric_disc(double u, double v, double& x, double& y);

}  // namespace cryptomatte::render
