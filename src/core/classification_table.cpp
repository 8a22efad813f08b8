#include <volren/core/classification_table.h>

#include <cassert>
#include <cmath>

namespace volren {

ClassificationTable::ClassificationTable(const TransferFunction1D& function, double value_min, double value_max,
                                         double step_world, std::size_t entries)
    : value_max_(value_max), step_world_(step_world) {
    assert(entries >= 2);
    if (!(value_max > value_min)) value_max_ = value_min + 1.0;
    const double width = value_max_ - value_min;
    entries_.resize(entries);
    value_min_ = static_cast<float>(value_min);
    index_scale_ = static_cast<float>(static_cast<double>(entries - 1) / width);
    last_index_ = static_cast<float>(entries - 1);
    for (std::size_t n = 0; n < entries; ++n) {
        const glm::dvec4 rgba = function.evaluate(value_min + width * static_cast<double>(n) / (entries - 1));
        const double alpha = corrected_opacity(rgba.a, step_world, function.opacity_unit_distance);
        entries_[n] = glm::vec4(glm::clamp(glm::dvec3(rgba), 0.0, 1.0), alpha);
    }
    opaque_prefix_.resize(entries + 1, 0);
    for (std::size_t n = 0; n < entries; ++n)
        opaque_prefix_[n + 1] = opaque_prefix_[n] + (entries_[n].a > 0.0f ? 1 : 0);
}

bool ClassificationTable::transparent_over(float value_lo, float value_hi) const {
    auto index = [this](float value) {
        const float position = std::clamp((value - value_min_) * index_scale_ + 0.5f, 0.0f, last_index_);
        return static_cast<std::size_t>(position);
    };
    const std::size_t lo = index(value_lo), hi = index(value_hi);
    const std::size_t first = lo > 0 ? lo - 1 : 0;
    const std::size_t last = std::min(hi + 1, entries_.size() - 1);
    return opaque_prefix_[last + 1] == opaque_prefix_[first];
}

double ClassificationTable::entry_value(std::size_t n) const {
    return value_min_ + (value_max_ - value_min_) * static_cast<double>(n) / static_cast<double>(entries_.size() - 1);
}

std::size_t ClassificationTable::recommended_entries(double value_min, double value_max, bool integer_data) {
    constexpr std::size_t minimum = 4096;
    constexpr std::size_t maximum = 65536;
    if (!integer_data) return maximum;
    const double span = std::max(0.0, value_max - value_min);
    const double wanted = span * 4.0 + 1.0;
    if (wanted >= static_cast<double>(maximum)) return maximum;
    return std::max(minimum, static_cast<std::size_t>(wanted));
}

}  // namespace volren
