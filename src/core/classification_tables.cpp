#include <volren/core/classification_tables.h>

#include <chrono>

#include <glm/vec4.hpp>

namespace volren {

ClassificationTables::ClassificationTables(const TransferFunction1D& function,
                                           const std::optional<TransferFunction2D>& function_2d,
                                           const std::optional<GradientOpacity>& gradient_opacity,
                                           const ClassificationTableSpec& spec, const ClassificationDomain& domain,
                                           double step_world)
    : function_1d_(function),
      function_2d_(function_2d),
      gradient_opacity_(gradient_opacity),
      spec_(spec),
      domain_(domain),
      step_world_(step_world) {
    build();
}

void ClassificationTables::set_transfer_functions(const TransferFunction1D& function,
                                                  const std::optional<TransferFunction2D>& function_2d,
                                                  const std::optional<GradientOpacity>& gradient_opacity) {
    function_1d_ = function;
    function_2d_ = function_2d;
    gradient_opacity_ = gradient_opacity;
    build();
}

void ClassificationTables::set_step(double step_world) {
    step_world_ = step_world;
    build();
}

std::size_t ClassificationTables::entries_1d() const {
    return ClassificationTable::recommended_entries(domain_.value_min, domain_.value_max, domain_.integer_data);
}

ClassificationTable ClassificationTables::table_1d_for_step(double step_world) const {
    return ClassificationTable(function_1d_, domain_.value_min, domain_.value_max, step_world, entries_1d());
}

void ClassificationTables::build() {
    table_1d_.reset();
    table_2d_.reset();
    preintegration_.reset();
    base_table_1d_.reset();
    base_table_2d_.reset();
    gradient_opacity_table_.reset();
    const auto gradient_opacity_start = std::chrono::steady_clock::now();
    if (gradient_opacity_) gradient_opacity_table_.emplace(*gradient_opacity_, domain_.max_gradient_magnitude);
    gradient_opacity_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - gradient_opacity_start).count();
    const double lo = domain_.value_min, hi = domain_.value_max, unit = function_1d_.opacity_unit_distance;
    const double gradient_max = domain_.max_gradient_magnitude;
    // A table for a step of one opacity unit distance holds the uncorrected opacity.
    if (spec_.base_tables) {
        if (function_2d_) base_table_2d_.emplace(*function_2d_, lo, hi, gradient_max, unit, unit);
        else base_table_1d_.emplace(function_1d_, lo, hi, unit, entries_1d());
    }
    switch (spec_.classification) {
    case Classification::post:
        if (function_2d_) table_2d_.emplace(*function_2d_, lo, hi, gradient_max, step_world_, unit);
        // Maximum intensity classifies one value per ray: the transfer function's own opacity, not one for a step.
        else
            table_1d_.emplace(function_1d_, lo, hi, reads_unit_distance_opacity(spec_.optics) ? unit : step_world_,
                              entries_1d());
        break;
    case Classification::preintegrated:
        preintegration_.emplace(function_1d_, lo, hi, step_world_, spec_.preintegration_resolution);
        break;
    case Classification::pre:
    case Classification::pre_grey: break;  // the base tables, corrected per sample by opacity_step_ratio()
    }
    ++revision_;
}

std::uint64_t ClassificationTables::bytes() const {
    if (preintegration_) {
        const std::uint64_t r = preintegration_->resolution();
        return r * r * sizeof(glm::vec4);
    }
    std::uint64_t bytes = gradient_opacity_bytes();
    // Each 1D entry: its RGBA and the running count of opaque entries (ClassificationTable).
    for (const auto* table : {&table_1d_, &base_table_1d_})
        if (*table) bytes += (*table)->size() * (sizeof(glm::vec4) + sizeof(std::uint32_t));
    for (const auto* table : {&table_2d_, &base_table_2d_})
        if (*table) bytes += (*table)->value_entries() * (*table)->gradient_entries() * sizeof(glm::vec4);
    return bytes;
}

}  // namespace volren
