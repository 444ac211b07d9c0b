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
    // The most pixels a metre at distance `distance` can span anywhere in the image: the
    // image's corners magnify by 1 + tan² of their angle off the axis.
    double max_pixels_per_unit(double distance) const noexcept;

    // The camera's frame: position and unit axes (right, up, forward), and tan(fov / 2).
    const Vec3& position() const noexcept { return position_; }
    const Vec3& right() const noexcept { return right_; }
    const Vec3& up() const noexcept { return up_; }
    const Vec3& forward() const noexcept { return forward_; }
    double tan_half_fov() const noexcept { return tan_half_; }
    double shutter_time(double time) const noexcept {
        return shutter_open_ + (shutter_close_ - shutter_open_) * time;
    }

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
