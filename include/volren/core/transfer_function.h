#pragma once
// One-dimensional transfer functions: data value -> colour and opacity, and the opacity correction for a step.

#include <cmath>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace volren {

struct TransferFunctionPoint {
    double value = 0.0;
    glm::dvec3 rgb{0.0};  ///< linear colour in [0,1]
    double alpha = 0.0;   ///< opacity of a slab opacity_unit_distance thick, in [0,1]
};

/// Piecewise-linear in the data value between control points sorted by value; constant beyond the first and
/// last point. Two points at the same value make a hard step: at exactly that value the later point wins.
struct TransferFunction1D {
    std::vector<TransferFunctionPoint> points;
    /// World-space thickness whose opacity the points' alpha gives (VTK's ScalarOpacityUnitDistance).
    double opacity_unit_distance = 1.0;

    /// (r, g, b, alpha) at a data value; (0,0,0,0) for a function without points or a non-finite value.
    glm::dvec4 evaluate(double value) const;
    /// True when every point's colour is grey (r == g == b).
    bool is_grey() const;
};

/// The opacity of a sample that stands for step_world world units, given the opacity alpha of a slab
/// opacity_unit_distance thick: 1 - (1 - alpha)^(step_world / opacity_unit_distance).
/// Evaluated as -expm1(log1p(-alpha) * ratio) so that tiny alphas and tiny steps do not round to zero;
/// alpha == 1 gives 1 for any positive step, a zero step gives 0, and the result is always in [0,1].
double corrected_opacity(double alpha, double step_world, double opacity_unit_distance);

/// The same law in float, for the renderers' inner loops: the opacity of `steps` (any length >= 0, also above 1)
/// of a medium whose opacity over one is alpha, 1 - (1 - alpha)^steps, as -expm1(log1p(-alpha) * steps). Zero
/// steps (or alpha <= 0) give 0 even for an opaque medium (log1p(-1) * 0 would be -inf * 0 = NaN); alpha >= 1 stays
/// 1 over any positive length. shaders/opacity.glsl has its GLSL twin of the same name.
inline float opacity_over(float alpha, float steps) {
    if (!(steps > 0.0f) || !(alpha > 0.0f)) return 0.0f;
    if (alpha >= 1.0f) return 1.0f;
    const float result = -std::expm1(std::log1p(-alpha) * steps);
    return result < 0.0f ? 0.0f : (result > 1.0f ? 1.0f : result);
}

}  // namespace volren
