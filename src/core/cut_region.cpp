#include <volren/core/cut_region.h>

#include <algorithm>
#include <cmath>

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
    // The separating-axis test between the crop box (world-aligned) and the grid's box, turned by its orthonormal
    // direction matrix (volume_grid.h): they share volume unless their projections onto one of the 15 candidate
    // axes (the world's three, the grid's three, the nine cross products) are apart, touching included. A grid
    // not turned needs only the world's axes; a turned one's axis-aligned bounds would accept a crop box near a
    // corner of those bounds that misses the grid itself.
    const glm::dvec3 crop_centre = 0.5 * (crop.min + crop.max), crop_half = 0.5 * (crop.max - crop.min);
    const glm::dmat3 axes = grid.direction();
    const glm::dvec3 grid_half = 0.5 * grid.spacing() * glm::dvec3(grid.dims() - 1);
    const glm::dvec3 grid_centre = grid.origin() + axes * grid_half;
    const glm::dvec3 between = grid_centre - crop_centre;
    auto apart_along = [&](const glm::dvec3& axis) {
        const double length = glm::length(axis);
        if (!(length > 1e-12)) return false;  // a cross product of parallel axes: no axis at all
        const double crop_radius =
            crop_half.x * std::abs(axis.x) + crop_half.y * std::abs(axis.y) + crop_half.z * std::abs(axis.z);
        double grid_radius = 0.0;
        for (int k = 0; k < 3; ++k)
            grid_radius += grid_half[k] * std::abs(glm::dot(axes[k], axis));
        return std::abs(glm::dot(between, axis)) >= crop_radius + grid_radius;
    };
    const glm::dvec3 world[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int a = 0; a < 3; ++a) {
        if (apart_along(world[a]) || apart_along(axes[a])) return false;
        for (int b = 0; b < 3; ++b)
            if (apart_along(glm::cross(world[a], axes[b]))) return false;
    }
    return true;
}

}  // namespace volren
