#include <volren/core/volume_grid.h>

#include <cmath>
#include <limits>
#include <string>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <volren/core/error.h>

namespace volren {

namespace {
void check_spacing(glm::dvec3 spacing) {
    for (int axis = 0; axis < 3; ++axis)
        if (!(spacing[axis] > 0.0) || !std::isfinite(spacing[axis]))
            throw Error("volume spacing must be positive and finite, got " + std::to_string(spacing[axis]));
}

void check_origin(glm::dvec3 origin) {
    for (int axis = 0; axis < 3; ++axis)
        if (!std::isfinite(origin[axis])) throw Error("volume origin must be finite");
}
}  // namespace

VolumeGrid::VolumeGrid(glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin)
    : dims_(dims), spacing_(spacing), origin_(origin) {
    if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0)
        throw Error("volume dims must be positive, got " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
                    std::to_string(dims.z));
    check_spacing(spacing);
    check_origin(origin);
}

void VolumeGrid::set_spacing(glm::dvec3 spacing) {
    check_spacing(spacing);
    spacing_ = spacing;
}

void VolumeGrid::set_origin(glm::dvec3 origin) {
    check_origin(origin);
    origin_ = origin;
}

void VolumeGrid::set_direction(const glm::dmat3& direction) {
    for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b)
            if (!std::isfinite(direction[a][b])) throw Error("volume direction must be finite");
        for (int b = a; b < 3; ++b) {
            const double expected = a == b ? 1.0 : 0.0;
            if (std::abs(glm::dot(direction[a], direction[b]) - expected) > 1e-6)
                throw Error(a == b ? "volume direction's axis " + std::to_string(a) + " is not of unit length"
                                   : "volume direction's axes " + std::to_string(a) + " and " + std::to_string(b) +
                                         " are not orthogonal (a sheared grid)");
        }
    }
    direction_ = direction;
    axis_aligned_ = direction == glm::dmat3(1.0);
}

glm::dvec3 VolumeGrid::world_bounds_min() const {
    glm::dvec3 lo(std::numeric_limits<double>::infinity());
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 pick((corner & 1) ? 1.0 : 0.0, (corner & 2) ? 1.0 : 0.0, (corner & 4) ? 1.0 : 0.0);
        lo = glm::min(lo, to_world(bounds_min() + pick * (bounds_max() - bounds_min())));
    }
    return lo;
}

glm::dvec3 VolumeGrid::world_bounds_max() const {
    glm::dvec3 hi(-std::numeric_limits<double>::infinity());
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 pick((corner & 1) ? 1.0 : 0.0, (corner & 2) ? 1.0 : 0.0, (corner & 4) ? 1.0 : 0.0);
        hi = glm::max(hi, to_world(bounds_min() + pick * (bounds_max() - bounds_min())));
    }
    return hi;
}

}  // namespace volren
