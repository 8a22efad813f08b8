#pragma once
// Test support: the chord of a line through a box by Liang-Barsky clipping, independent of the renderer's slab code,
// for the closed-form (constant volume) checks.

#include <algorithm>
#include <span>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace volren::test {

/// Length of origin + t*direction (t >= 0, direction unit) inside the closed box [lo, hi]; 0 when it misses.
inline double chord_length(glm::dvec3 origin, glm::dvec3 direction, glm::dvec3 lo, glm::dvec3 hi) {
    double t0 = 0.0, t1 = 1e300;
    for (int axis = 0; axis < 3; ++axis) {
        const double p[2] = {-direction[axis], direction[axis]};
        const double q[2] = {origin[axis] - lo[axis], hi[axis] - origin[axis]};
        for (int side = 0; side < 2; ++side) {
            if (p[side] == 0.0) {
                if (q[side] < 0.0) return 0.0;
                continue;
            }
            const double r = q[side] / p[side];
            if (p[side] < 0.0) t0 = std::max(t0, r);
            else t1 = std::min(t1, r);
        }
    }
    return std::max(0.0, t1 - t0);
}

/// A plane kept on the side its normal points into: normal . (x - point) >= 0.
struct KeptHalfSpace {
    glm::dvec3 point, normal;
};

/// Length of origin + t*direction (t >= 0, direction unit) inside the box [lo, hi] and every half-space: the
/// box's Liang-Barsky interval, then each plane's crossing t = n . (point - origin) / n . direction bounding it
/// from below (n . direction > 0) or above. World coordinates, written apart from the renderers' index-space
/// cut_interval, so that the two are independent.
inline double cut_chord_length(glm::dvec3 origin, glm::dvec3 direction, glm::dvec3 lo, glm::dvec3 hi,
                               std::span<const KeptHalfSpace> planes) {
    double t0 = 0.0, t1 = 1e300;
    for (int axis = 0; axis < 3; ++axis) {
        if (direction[axis] == 0.0) {
            if (origin[axis] < lo[axis] || origin[axis] > hi[axis]) return 0.0;
            continue;
        }
        const double a = (lo[axis] - origin[axis]) / direction[axis], b = (hi[axis] - origin[axis]) / direction[axis];
        t0 = std::max(t0, std::min(a, b));
        t1 = std::min(t1, std::max(a, b));
    }
    for (const KeptHalfSpace& plane : planes) {
        const double rate = glm::dot(plane.normal, direction);
        const double distance = glm::dot(plane.normal, plane.point - origin);
        if (rate == 0.0) {
            if (distance > 0.0) return 0.0;  // origin on the cut-away side, parallel
            continue;
        }
        if (rate > 0.0) t0 = std::max(t0, distance / rate);
        else t1 = std::min(t1, distance / rate);
    }
    return std::max(0.0, t1 - t0);
}

}  // namespace volren::test
