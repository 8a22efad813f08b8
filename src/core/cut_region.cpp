#include <volren/core/cut_region.h>

#include <algorithm>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

namespace volren {

std::vector<HalfSpace> index_space_half_spaces(const CutRegion& cut, const VolumeGrid& grid) {
    std::vector<HalfSpace> world;
    if (cut.crop) {
        for (int axis = 0; axis < 3; ++axis) {
            glm::dvec3 normal(0.0);
            normal[axis] = 1.0;
            world.push_back({normal, -cut.crop->min[axis]});  // x_axis >= min
            world.push_back({-normal, cut.crop->max[axis]});  // x_axis <= max
        }
    }
    for (const ClipPlane& plane : cut.clip_planes)
        world.push_back({plane.normal, -glm::dot(plane.normal, plane.point)});
    std::vector<HalfSpace> index;
    index.reserve(world.size());
    const glm::dmat3 direction_transposed = glm::transpose(grid.direction());
    for (const HalfSpace& h : world) {
        const glm::dvec3 frame_normal = grid.axis_aligned() ? h.normal : direction_transposed * h.normal;
        index.push_back({frame_normal * grid.spacing(), glm::dot(h.normal, grid.origin()) + h.offset});
    }
    return index;
}

std::optional<RayInterval> cut_interval(const Ray& ray, RayInterval interval, std::span<const HalfSpace> half_spaces) {
    for (const HalfSpace& h : half_spaces) {
        // n . (o + t d) + c >= 0:  s + t r >= 0 with s the origin's signed value and r the rate along the ray.
        const double s = h.signed_value(ray.origin);
        const double r = glm::dot(h.normal, ray.direction);
        if (r == 0.0) {
            if (!(s >= 0.0)) return std::nullopt;  // parallel and outside (or a NaN): all of it is cut away
            continue;
        }
        const double t = -s / r;
        if (r > 0.0) interval.t_enter = std::max(interval.t_enter, t);
        else interval.t_exit = std::min(interval.t_exit, t);
        if (!(interval.t_enter <= interval.t_exit)) return std::nullopt;
    }
    return interval;
}

bool crop_overlaps(const CropBox& crop, const VolumeGrid& grid) {
    const glm::dvec3 low = grid.world_bounds_min(), high = grid.world_bounds_max();
    for (int axis = 0; axis < 3; ++axis)
        if (!(crop.min[axis] < high[axis] && crop.max[axis] > low[axis])) return false;
    return true;
}

}  // namespace volren
