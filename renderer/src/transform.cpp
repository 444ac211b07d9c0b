#include <cryptomatte/render/transform.h>

#include <numbers>

namespace cryptomatte::render {

namespace {

// R = Rz · Ry · Rx, so X is applied first.
void rotation(const Vec3& degrees, double r[3][3]) {
    const double k = std::numbers::pi / 180.0;
    const double cx = std::cos(degrees.x * k), sx = std::sin(degrees.x * k);
    const double cy = std::cos(degrees.y * k), sy = std::sin(degrees.y * k);
    const double cz = std::cos(degrees.z * k), sz = std::sin(degrees.z * k);
    r[0][0] = cy * cz;
    r[0][1] = sx * sy * cz - cx * sz;
    r[0][2] = cx * sy * cz + sx * sz;
    r[1][0] = cy * sz;
    r[1][1] = sx * sy * sz + cx * cz;
    r[1][2] = cx * sy * sz - sx * cz;
    r[2][0] = -sy;
    r[2][1] = sx * cy;
    r[2][2] = cx * cy;
}

}  // namespace

Affine object_to_world(const Pose& pose) {
    double r[3][3];
    rotation(pose.rotate, r);
    Affine m;
    const double s[3] = {pose.scale.x, pose.scale.y, pose.scale.z};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m.linear[i][j] = r[i][j] * s[j];
    m.offset = pose.translate;
    return m;
}

Affine world_to_object(const Pose& pose) {
    double r[3][3];
    rotation(pose.rotate, r);
    Affine m;
    const double s[3] = {pose.scale.x, pose.scale.y, pose.scale.z};
    // S⁻¹ · Rᵀ · (p − T)
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m.linear[i][j] = r[j][i] / s[i];
    m.offset = -m.vector(pose.translate);
    return m;
}

Pose lerp(const Pose& a, const Pose& b, double t) {
    return {lerp(a.translate, b.translate, t), lerp(a.rotate, b.rotate, t),
            lerp(a.scale, b.scale, t)};
}

Bounds3 motion_bounds(const Motion& motion, const Bounds3& object_bounds) {
    Bounds3 world;
    for (const Pose* pose : {&motion.open, &motion.close}) {
        const Affine m = object_to_world(*pose);
        for (int c = 0; c < 8; ++c) world.extend(m.point(object_bounds.corner(c)));
    }
    if (motion.open.rotate == motion.close.rotate) return world;
    // Without a rotation change every point moves on a straight line, so the two end boxes
    // bound the path. With one, bound each point by its distance from the object's origin,
    // scaled by the largest scale, around the translation's path.
    double reach = 0.0;
    for (int c = 0; c < 8; ++c) reach = std::max(reach, length(object_bounds.corner(c)));
    double largest = 0.0;
    for (const Pose* pose : {&motion.open, &motion.close})
        for (int axis = 0; axis < 3; ++axis)
            largest = std::max(largest, std::abs(pose->scale[axis]));
    reach *= largest;
    const Vec3 r{reach, reach, reach};
    for (const Pose* pose : {&motion.open, &motion.close}) {
        world.extend(pose->translate - r);
        world.extend(pose->translate + r);
    }
    return world;
}

}  // namespace cryptomatte::render
