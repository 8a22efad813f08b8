#pragma once
// A transfer function baked for one data range and one step length: what the raycaster's inner loop reads.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec4.hpp>

#include <volren/core/table_index.h>
#include <volren/core/transfer_function.h>

namespace volren {

/// Entries uniformly spaced over [value_min, value_max]; entry n holds the transfer function's colour and the
/// opacity already corrected for step_world (corrected_opacity). Rebuild it when the function, the data range
/// or the step changes.
class ClassificationTable {
public:
    /// entries >= 2. A degenerate range (value_max <= value_min) is widened to [value_min, value_min + 1].
    ClassificationTable(const TransferFunction1D& function, double value_min, double value_max, double step_world,
                        std::size_t entries);

    /// The number of entries a table for this data needs: 16-bit and float data get up to 65536 entries, never
    /// a 256-entry table stretched over a wide range; integer data get at least 4 entries per integer step.
    static std::size_t recommended_entries(double value_min, double value_max, bool integer_data);

    /// The entry nearest to a value (clamped at both ends). value must be finite.
    const glm::vec4& lookup(float value) const {
        float position = (value - value_min_) * index_scale_ + 0.5f;
        position = std::clamp(position, 0.0f, last_index_);
        return entries_[static_cast<std::size_t>(position)];
    }

    /// True when every entry that a value in [value_lo, value_hi] can map to through lookup() has zero opacity.
    /// Conservative for empty-space skipping: one extra entry on each side absorbs rounding. O(1).
    bool transparent_over(float value_lo, float value_hi) const;

    std::size_t size() const { return entries_.size(); }
    const glm::vec4& entry(std::size_t n) const { return entries_[n]; }
    double value_min() const { return value_min_; }
    double value_max() const { return value_max_; }
    double step_world() const { return step_world_; }
    /// The data value entry n stands for.
    double entry_value(std::size_t n) const;
    /// The mapping lookup() applies, for the shaders.
    TableIndex index_mapping() const { return {value_min_, index_scale_, last_index_}; }

private:
    std::vector<glm::vec4> entries_;            ///< rgb = colour, a = corrected opacity
    std::vector<std::uint32_t> opaque_prefix_;  ///< opaque_prefix_[n]: entries before n with non-zero opacity
    float value_min_;
    float index_scale_;
    float last_index_;
    double value_max_;
    double step_world_;
};

}  // namespace volren
