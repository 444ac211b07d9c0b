// Object placement: scale, then rotate (Euler X, then Y, then Z, in degrees), then translate;
// with motion blur, a pose at shutter open and one at close, interpolated component-wise.
#pragma once

#include <cryptomatte/render/math.h>

namespace cryptomatte::render {

struct Pose {
    Vec3 translate;
    Vec3 rotate;  // degrees about X, Y, Z, applied in that order
    Vec3 scale{1.0, 1.0, 1.0};

    friend bool operator==(const Pose&, const Pose&) = default;
};

Affine object_to_world(const Pose& pose);
// The exact inverse, built from the parts (scale components must not be 0).
Affine world_to_object(const Pose& pose);
Pose lerp(const Pose& a, const Pose& b, double t);

// Time 0 is shutter open and 1 is shutter close of the motion (the camera's shutter interval
// picks the part of it that is exposed).
struct Motion {
    Pose open;
    Pose close;

    bool moving() const { return !(open == close); }
    Pose at(double time) const { return moving() ? lerp(open, close, time) : open; }
};

// World-space bounds of `object_bounds` over every time in [0, 1], conservative for rotation.
Bounds3 motion_bounds(const Motion& motion, const Bounds3& object_bounds);

}  // namespace cryptomatte::render
