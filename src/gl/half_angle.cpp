#include "half_angle.h"

#include <algorithm>
#include <cmath>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>

#include "slice_geometry.h"

namespace volren::gl {

HalfAngleSlicing half_angle_slicing(const glm::dvec3& view_direction, const glm::dvec3& to_light, double step_world) {
    HalfAngleSlicing slicing;
    const glm::dvec3 light_travel = -to_light;
    // Kniss et al. 2002, section 5: the half vector of the view and the light when the light comes from the
    // viewer's side, of the inverted view and the light otherwise. Neither sum can vanish: the two vectors added are
    // at most 90 degrees apart, so the sum is at least sqrt(2) long.
    slicing.eye_front_to_back = glm::dot(view_direction, light_travel) >= 0.0;
    const glm::dvec3 eye_side = slicing.eye_front_to_back ? view_direction : -view_direction;
    slicing.normal = glm::normalize(eye_side + light_travel);
    slicing.spacing = step_world * std::abs(glm::dot(slicing.normal, view_direction));
    return slicing;
}

std::vector<double> half_angle_offsets(const glm::dvec3& box_min, const glm::dvec3& box_max,
                                       const HalfAngleSlicing& slicing, double phase) {
    // slice_offsets orders planes back to front for a camera looking along its direction: looking along -normal,
    // "back" is the smallest dot(normal, x), which is where the light enters.
    return slice_offsets(box_min, box_max, -slicing.normal, slicing.spacing, phase);
}

bool slices_sorted_for_eye(const glm::dvec3& box_min, const glm::dvec3& box_max, const HalfAngleSlicing& slicing,
                           const glm::dvec3& eye) {
    // Front to back, a ray crosses the slices in increasing dot(normal, x) when dot(normal, ray) > 0, which holds
    // for every ray to a point x with dot(normal, x - eye) > 0; back to front the signs reverse.
    const double sign = slicing.eye_front_to_back ? 1.0 : -1.0;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 x((corner & 1) ? box_max.x : box_min.x, (corner & 2) ? box_max.y : box_min.y,
                           (corner & 4) ? box_max.z : box_min.z);
        if (!(sign * glm::dot(slicing.normal, x - eye) > 0.0)) return false;
    }
    return true;
}

glm::dmat4 light_view_projection(const glm::dvec3& to_light, double radius) {
    // Any up vector not parallel to the light: the axis least aligned with it.
    glm::dvec3 up(0.0);
    int least = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(to_light[a]) < std::abs(to_light[least])) least = a;
    up[least] = 1.0;
    const glm::dvec3 eye = to_light * (radius * 1.01);
    const glm::dmat4 view = glm::lookAt(eye, glm::dvec3(0.0), up);
    return glm::ortho(-radius, radius, -radius, radius, 0.0, radius * 2.03) * view;
}

int light_buffer_size(double radius, double smallest_spacing, int stride, int max_size) {
    const double texels = std::ceil(2.0 * radius / (smallest_spacing * stride));
    return static_cast<int>(std::clamp(texels, 16.0, static_cast<double>(std::max(max_size, 16))));
}

}  // namespace volren::gl
