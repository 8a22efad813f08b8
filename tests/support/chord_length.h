#pragma once
// Test support: the chord of a line through a box by Liang-Barsky clipping, independent of the renderer's slab code,
// for the closed-form (constant volume) checks.

#include <algorithm>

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

}  // namespace volren::test
