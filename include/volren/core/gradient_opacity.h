#pragma once
// Gradient opacity (VTK's vtkVolumeProperty::SetGradientOpacity): a piecewise-linear function of the gradient
// magnitude that scales each sample's opacity, so that homogeneous regions fade and boundaries stand out (Levoy
// 1988's observation behind his region boundaries, as a separate control).

#include <cstddef>
#include <vector>

#include <volren/core/table_index.h>

namespace volren {

struct GradientOpacityPoint {
    double gradient_magnitude = 0.0;  ///< "value": |grad f| in value per world unit, >= 0
    double alpha = 1.0;               ///< the factor at that magnitude, in [0,1]
};

/// Piecewise-linear in the gradient magnitude between points sorted by it; constant beyond the first and the last.
///
/// The factor g scales the medium's extinction, not the opacity of a step: a sample whose transfer function gives
/// opacity alpha for its step gets 1 - (1 - alpha)^g (opacity_over(alpha, g), transfer_function.h). For small opacities
/// this is VTK's alpha * g; unlike VTK's product it does not depend on the step (the opacity of n steps of one medium
/// is the opacity of one step n times as long), so the sampling error of docs/accuracy.md stays a sampling error, and a
/// light volume's extinction is exactly g times the transfer function's.
struct GradientOpacity {
    std::vector<GradientOpacityPoint> points;

    /// The factor at a gradient magnitude; 1 for a function without points, 0 for a non-finite magnitude.
    double evaluate(double gradient_magnitude) const;
    /// The largest magnitude at which the function changes (its last point's).
    double last_magnitude() const { return points.empty() ? 0.0 : points.back().gradient_magnitude; }
};

/// The entries of a GradientOpacityTable: 4096 resolve a magnitude to 1/8190 of the table's span, so that the
/// factor of a function whose slope is at most 1 per span is off by at most 1.3e-4 (nearest entry).
inline constexpr std::size_t gradient_opacity_entries = 4096;

/// The function sampled at entries uniformly spaced over [0, magnitude_max]; lookup() takes the nearest entry
/// (table_index.h), clamped, so a magnitude beyond magnitude_max reads the last entry.
class GradientOpacityTable {
public:
    /// magnitude_max: the data's largest gradient magnitude; the table spans [0, magnitude_max] (a lookup beyond
    /// reads the last entry), or [0, function.last_magnitude()] when magnitude_max is 0, or [0, 1] when that is 0
    /// too (or below 1e-30, where a float scale would overflow).
    GradientOpacityTable(const GradientOpacity& function, double magnitude_max,
                         std::size_t entries = gradient_opacity_entries);

    /// A NaN magnitude (a gradient next to a NaN voxel) reads entry 0, never an index computed from NaN.
    float lookup(float gradient_magnitude) const {
        float position = gradient_magnitude * scale_ + 0.5f;
        position = !(position >= 0.0f) ? 0.0f : (position > last_ ? last_ : position);
        return entries_[static_cast<std::size_t>(position)];
    }
    /// True when every entry a magnitude in [lo, hi] can map to is 0 (one extra entry on each side, as the
    /// classification tables' transparent_over).
    bool zero_over(float lo, float hi) const;

    std::size_t size() const { return entries_.size(); }
    const std::vector<float>& entries() const { return entries_; }
    double magnitude_max() const { return magnitude_max_; }
    /// The mapping lookup() applies, for the shaders (its minimum is 0).
    TableIndex index_mapping() const { return {0.0f, scale_, last_}; }

private:
    std::vector<float> entries_;
    std::vector<std::size_t> nonzero_prefix_;  ///< nonzero_prefix_[n]: entries before n that are not 0
    double magnitude_max_;
    float scale_, last_;
};

}  // namespace volren
