#pragma once
// Gradients of the scalar field, computed once per volume, in world units (value per world unit).

#include <optional>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include <volren/core/volume.h>

namespace volren {

enum class GradientOperator {
    central,  ///< central differences, one-sided at the border
    sobel,    ///< the 3x3x3 Sobel operator (derivative along the axis, [1,2,1] smoothing across it)
    /// the 3x3x3 Zucker-Hummel operator (Zucker & Hummel 1981): the central difference along the axis, its 9
    /// neighbour pairs weighted by 1 (face), 1/sqrt(2) (edge), 1/sqrt(3) (corner) by their distance from the axis
    zucker_hummel,
};

std::string_view to_string(GradientOperator op);
std::optional<GradientOperator> parse_gradient_operator(std::string_view name);

/// One gradient per voxel, in the volume's x-fastest order, spacing-aware.
/// Voxels whose stencil touches a NaN or Inf voxel get a zero gradient, so gradients are always finite.
std::vector<glm::vec3> compute_gradients(const Volume& volume, GradientOperator op);

/// The gradients compute_gradients gives at the voxels [first, first + count) of a volume of `dims` (every one
/// inside it), bit for bit, computed from a box of its values only: box_values (as float, x fastest) hold the
/// voxels [box_first, box_first + box_size), which must include every voxel the operator reads around those
/// voxels (one voxel each way, clamped into the volume). out: count.x * count.y * count.z gradients, x fastest.
/// What a brick's gradients are computed with (bricked_volume.h).
void compute_gradient_box(const float* box_values, glm::ivec3 box_first, glm::ivec3 box_size, glm::ivec3 dims,
                          glm::dvec3 spacing, GradientOperator op, glm::ivec3 first, glm::ivec3 count, glm::vec3* out);

}  // namespace volren
