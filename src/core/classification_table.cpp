#include <volren/classification_table.h>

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

} // namespace volren
