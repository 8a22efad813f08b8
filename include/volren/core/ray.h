#pragma once
// Rays and their intersection with the volume's axis-aligned bounds.

#include <optional>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec3.hpp>

namespace volren {

struct Ray {
    glm::dvec3 origin{0.0};
    glm::dvec3 direction{0.0, 0.0, -1.0};  ///< unit length
};

struct RayInterval {
    double t_enter = 0.0;
    double t_exit = 0.0;
};

/// The parameter interval where origin + t*direction lies inside the closed box [box_min, box_max], clipped to
/// t >= 0 (nothing behind the ray's origin). Robust for direction components that are exactly zero (rays
/// parallel to a face: inside when the origin lies within the slab, faces included), for grazing rays and for
/// an origin inside the box (t_enter = 0). std::nullopt when the ray misses; a ray touching only an edge or a
/// corner returns an interval of zero length. A flat box (box_min == box_max on an axis) is allowed.
std::optional<RayInterval> intersect_box(const Ray& ray, const glm::dvec3& box_min, const glm::dvec3& box_max);

}  // namespace volren
