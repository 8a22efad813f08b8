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

}  // namespace volren
