#include <cryptomatte/render/camera.h>

#include <numbers>

namespace cryptomatte::render {

void concentric_disc(double u, double v, double& x, double& y) {
    const double a = 2.0 * u - 1.0;
    const double b = 2.0 * v - 1.0;
    if (a == 0.0 && b == 0.0) {
        x = y = 0.0;
        return;
    }
    const double quarter = 0.25 * std::numbers::pi;
    double r, phi;
    if (std::abs(a) > std::abs(b)) {
        r = a;
        phi = quarter * (b / a);
    } else {
        r = b;
        phi = 2.0 * quarter - quarter * (a / b);
    }
    x = r * std::cos(phi);
    y = r * std::sin(phi);
}

CameraRays::CameraRays(const Camera& camera)
    : position_(camera.position),
      width_(camera.width),
      height_(camera.height),
      shutter_open_(camera.shutter_open),
      shutter_close_(camera.shutter_close) {
    forward_ = normalize(camera.look_at - camera.position);
    right_ = normalize(cross(forward_, camera.up));
    up_ = cross(right_, forward_);
    tan_half_ = std::tan(0.5 * camera.fov * std::numbers::pi / 180.0);
    pixels_per_tan_ = 0.5 * camera.width / tan_half_;
    // The film width and the field of view give the focal length; f-stop N gives an aperture
    // of diameter f / N. Scene units are metres.
    focal_length_mm_ = 0.5 * camera.film_width / tan_half_;
    lens_radius_ = camera.fstop > 0.0 ? 0.5 * focal_length_mm_ / camera.fstop / 1000.0 : 0.0;
    focus_ = camera.focus_distance > 0.0 ? camera.focus_distance
                                         : dot(camera.look_at - camera.position, forward_);
}

double CameraRays::max_pixels_per_unit(double distance) const noexcept {
    const double tx = tan_half_;
    const double ty = tan_half_ * height_ / width_;
    return pixels_per_tan_ * (1.0 + tx * tx + ty * ty) / distance;
}

Ray CameraRays::generate(const CameraSample& s) const {
    const double sx = (2.0 * s.film_x / width_ - 1.0) * tan_half_;
    const double sy = (1.0 - 2.0 * s.film_y / height_) * tan_half_ * height_ / width_;
    const Vec3 direction = forward_ + right_ * sx + up_ * sy;
    Ray ray{position_, direction, shutter_time(s.time)};
    if (lens_radius_ > 0.0) {
        double lx, ly;
        concentric_disc(s.lens_u, s.lens_v, lx, ly);
        const Vec3 focus_point = position_ + direction * focus_;
        ray.origin = position_ + (right_ * lx + up_ * ly) * lens_radius_;
        // Rescaled so the view-axis component stays 1.
        ray.direction = (focus_point - ray.origin) / focus_;
    }
    return ray;
}

}  // namespace cryptomatte::render
