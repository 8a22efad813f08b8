#include <volren/core/ray.h>

#include <algorithm>
#include <limits>

namespace volren {

std::optional<RayInterval> intersect_box(const Ray& ray, const glm::dvec3& box_min, const glm::dvec3& box_max) {
    // Slab method (Kay & Kajiya 1986), with zero direction components handled explicitly: dividing by zero
    // would give 0 * inf = NaN for an origin on a face.
    double t_enter = 0.0;
    double t_exit = std::numeric_limits<double>::infinity();
    for (int axis = 0; axis < 3; ++axis) {
        const double o = ray.origin[axis];
        const double d = ray.direction[axis];
        if (d == 0.0) {
            if (o < box_min[axis] || o > box_max[axis]) return std::nullopt;
            continue;
        }
        double t0 = (box_min[axis] - o) / d;
        double t1 = (box_max[axis] - o) / d;
        if (t0 > t1) std::swap(t0, t1);
        t_enter = std::max(t_enter, t0);
        t_exit = std::min(t_exit, t1);
        if (t_enter > t_exit) return std::nullopt;
    }
    if (!(t_exit < std::numeric_limits<double>::infinity())) return std::nullopt;  // zero direction vector
    return RayInterval{t_enter, t_exit};
}

}  // namespace volren
