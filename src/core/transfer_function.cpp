#include <volren/core/transfer_function.h>

#include <algorithm>
#include <cmath>

namespace volren {

glm::dvec4 TransferFunction1D::evaluate(double value) const {
    if (points.empty() || !std::isfinite(value)) return glm::dvec4(0.0);
    auto as_rgba = [](const TransferFunctionPoint& p) { return glm::dvec4(p.rgb, p.alpha); };
    if (value < points.front().value) return as_rgba(points.front());
    if (value >= points.back().value) return as_rgba(points.back());
    // First point strictly above value: with a step (two equal values) the later point wins at the value.
    const auto upper = std::upper_bound(points.begin(), points.end(), value,
                                        [](double v, const TransferFunctionPoint& p) { return v < p.value; });
    const auto& hi = *upper;
    const auto& lo = *(upper - 1);
    const double width = hi.value - lo.value;
    const double t = width > 0.0 ? (value - lo.value) / width : 1.0;
    return glm::mix(as_rgba(lo), as_rgba(hi), t);
}

bool TransferFunction1D::is_grey() const {
    return std::all_of(points.begin(), points.end(),
                       [](const TransferFunctionPoint& p) { return p.rgb.r == p.rgb.g && p.rgb.g == p.rgb.b; });
}

double corrected_opacity(double alpha, double step_world, double opacity_unit_distance) {
    alpha = std::clamp(alpha, 0.0, 1.0);
    if (!(step_world > 0.0) || alpha == 0.0) return 0.0;
    if (alpha == 1.0) return 1.0;
    const double ratio = step_world / opacity_unit_distance;
    // 1 - (1 - alpha)^ratio without cancellation: log1p keeps tiny alphas, expm1 keeps tiny results.
    const double corrected = -std::expm1(std::log1p(-alpha) * ratio);
    return std::clamp(corrected, 0.0, 1.0);
}

}  // namespace volren
