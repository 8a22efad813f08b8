#include <volren/core/gradient_opacity.h>

#include <algorithm>
#include <cassert>
#include <cmath>

namespace volren {

double GradientOpacity::evaluate(double gradient_magnitude) const {
    if (points.empty()) return 1.0;
    if (!std::isfinite(gradient_magnitude)) return 0.0;
    if (gradient_magnitude <= points.front().gradient_magnitude) return points.front().alpha;
    if (gradient_magnitude >= points.back().gradient_magnitude) return points.back().alpha;
    // The first point beyond the magnitude; the one before it is at or below (two at one magnitude: a step).
    const auto after = std::upper_bound(
        points.begin(), points.end(), gradient_magnitude,
        [](double magnitude, const GradientOpacityPoint& point) { return magnitude < point.gradient_magnitude; });
    const GradientOpacityPoint& b = *after;
    const GradientOpacityPoint& a = *(after - 1);
    const double t = (gradient_magnitude - a.gradient_magnitude) / (b.gradient_magnitude - a.gradient_magnitude);
    return a.alpha + (b.alpha - a.alpha) * t;
}

GradientOpacityTable::GradientOpacityTable(const GradientOpacity& function, double magnitude_max, std::size_t entries) {
    assert(entries >= 2);
    // The data's magnitudes only (a lookup past them clamps): points far beyond them would otherwise squeeze every
    // sample into the first entries. Without gradients, the function's own span; a span too small for a float
    // scale (or none at all) is taken as 1.
    magnitude_max_ = magnitude_max > 0.0 ? magnitude_max : function.last_magnitude();
    if (!(magnitude_max_ > 1e-30) || !std::isfinite(magnitude_max_)) magnitude_max_ = 1.0;
    scale_ = static_cast<float>(static_cast<double>(entries - 1) / magnitude_max_);
    last_ = static_cast<float>(entries - 1);
    entries_.resize(entries);
    for (std::size_t n = 0; n < entries; ++n)
        entries_[n] = static_cast<float>(
            std::clamp(function.evaluate(magnitude_max_ * static_cast<double>(n) / (entries - 1)), 0.0, 1.0));
    nonzero_prefix_.resize(entries + 1, 0);
    for (std::size_t n = 0; n < entries; ++n)
        nonzero_prefix_[n + 1] = nonzero_prefix_[n] + (entries_[n] > 0.0f);
}

bool GradientOpacityTable::zero_over(float lo, float hi) const {
    auto index = [this](float magnitude) {
        return static_cast<std::size_t>(std::clamp(magnitude * scale_ + 0.5f, 0.0f, last_));
    };
    const std::size_t first = index(lo) > 0 ? index(lo) - 1 : 0;
    const std::size_t last = std::min(index(hi) + 1, entries_.size() - 1);
    return nonzero_prefix_[last + 1] == nonzero_prefix_[first];
}

}  // namespace volren
