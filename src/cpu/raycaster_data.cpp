#include "raycaster_data.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include <glm/geometric.hpp>

#include <volren/core/error.h>
#include <volren/core/gradient.h>

#include "preclassification.h"

namespace volren {

namespace {

std::string format_number(double value) {
    std::ostringstream out;
    out << std::setprecision(6) << value;
    return out.str();
}

// Catmull-Rom's weights sum to 1 but reach an absolute sum of 1.25 per axis: a reconstruction can leave the
// voxel range by up to 1.25^3 times its half-width around the midpoint.
constexpr float catmull_rom_overshoot = 1.25f * 1.25f * 1.25f;

cpu::CellRange widen_for_overshoot(cpu::CellRange range) {
    const float mid = 0.5f * (range.value_min + range.value_max);
    const float half = 0.5f * (range.value_max - range.value_min) * catmull_rom_overshoot;
    return {mid - half, mid + half, range.gradient_max * catmull_rom_overshoot};
}

} // namespace

glm::vec4 CpuRaycasterData::base_classification(std::size_t n) const {
    const double value = volume->value(n);
    if (!std::isfinite(value)) return glm::vec4(0.0f);
    if (base_table_2d) return base_table_2d->lookup(static_cast<float>(value), glm::length(gradients[n]));
    return base_table_1d->lookup(static_cast<float>(value));
}

cpu::LightVolume CpuRaycasterData::build_light_volume(const glm::dvec3& to_light) const {
    // Extinction per world unit from the opacity of a slab one opacity unit distance thick (Max 1995:
    // alpha = 1 - exp(-sigma * d)); an opaque voxel is capped so that its depth stays finite.
    const float inverse_unit = static_cast<float>(1.0 / function_1d.opacity_unit_distance);
    auto extinction_of = [inverse_unit](float alpha) {
        return -std::log1p(-std::min(alpha, 1.0f - 1e-6f)) * inverse_unit;
    };
    // 1D functions read the voxels directly (no per-voxel type switch); NaN/Inf voxels are transparent.
    if (base_table_1d && volume->type() == ScalarType::uint8) {
        const std::uint8_t* voxels = volume->data<std::uint8_t>().data();
        return cpu::LightVolume(grid, spacing, to_light, light_stride, [&](std::size_t n) {
            return extinction_of(base_table_1d->lookup(static_cast<float>(voxels[n])).a);
        });
    }
    if (base_table_1d) {
        const float* voxels = float_voxels();
        return cpu::LightVolume(grid, spacing, to_light, light_stride, [&](std::size_t n) {
            return std::isfinite(voxels[n]) ? extinction_of(base_table_1d->lookup(voxels[n]).a) : 0.0f;
        });
    }
    return cpu::LightVolume(grid, spacing, to_light, light_stride,
                            [&](std::size_t n) { return extinction_of(base_classification(n).a); });
}

double CpuRaycasterData::checked_step_world(double step_voxels) const {
    const double smallest_spacing = std::min({spacing.x, spacing.y, spacing.z});
    const double world = step_voxels * smallest_spacing;
    if (!(world > 0.0) || !std::isfinite(world))
        throw Error("sampling.step: gives a world step that is not a positive number");
    // A bound on the work per ray, so that an absurdly small step is an error rather than a render that never ends.
    const glm::dvec3 extent = volume->bounds_max() - volume->bounds_min();
    constexpr double max_samples_per_ray = 1e8;  // also keeps the per-ray sample count within an int
    if (glm::length(extent) / world > max_samples_per_ray)
        throw Error("sampling.step: " + format_number(step_voxels) +
                    " voxels would take more than 1e8 samples per ray through this volume");
    return world;
}

float CpuRaycasterData::termination_threshold(double threshold) {
    // A threshold of 1 switches termination off: every sample is taken even once a ray is opaque (what the
    // thesis's "ERT off" sample counts measure). Opacity never exceeds 1, so 2 is never reached.
    return threshold >= 1.0 ? 2.0f : static_cast<float>(threshold);
}

void CpuRaycasterData::set_sampling(double step_voxels, double early_termination_threshold) {
    if (classification != Classification::post || optics == Optics::maximum_intensity)
        throw Error("sampling: only a post-classified emissive or absorbing scene can be re-sampled");
    step_world = checked_step_world(step_voxels);
    early_termination = termination_threshold(early_termination_threshold);
    const double unit = function_1d.opacity_unit_distance;
    if (function_2d) {
        table_2d.emplace(*function_2d, statistics.min, statistics.max, max_gradient_magnitude, step_world, unit);
    } else {
        const bool integer_data = volume->type() != ScalarType::float32;
        table_1d.emplace(function_1d, statistics.min, statistics.max, step_world,
                         ClassificationTable::recommended_entries(statistics.min, statistics.max, integer_data));
    }
    plan.step = step_voxels;
    plan.early_termination = early_termination_threshold;
}

CpuRaycasterData::CpuRaycasterData(const Scene& scene, const StageForcing& forcing) {
    const auto start = std::chrono::steady_clock::now();
    if (!scene.volume) throw Error("cpu renderer: the scene's volume is not loaded");
    plan = make_render_plan(scene, forcing);
    optics = scene.optics;
    shadows = scene.shadows.has_value();
    light_stride = scene.shadows ? scene.shadows->stride() : 1;
    if (scene.classification == Classification::preintegrated && scene.transfer_function_2d)
        throw Error("classification: preintegrated needs a 1d transfer function");
    // Scenes built in code skip the parser's checks (scene.cpp, check_optics): the kernels rely on these.
    if (scene.optics == Optics::maximum_intensity &&
        (scene.classification != Classification::post || scene.transfer_function_2d))
        throw Error("optics: maximum_intensity needs classification post and a 1d transfer function");
    if (scene.optics == Optics::emission && scene.classification == Classification::preintegrated)
        throw Error("optics: emission with classification preintegrated is not available");
    volume = scene.volume;
    grid = cpu::SampleGrid(volume->dims());
    spacing = volume->spacing();
    origin = volume->origin();
    classification = plan.classification;
    if (plan.shading && scene.shading) shading = scene.shading->in_frame_of(*volume);  // rays march in the frame
    early_termination = termination_threshold(plan.early_termination);
    jitter = scene.sampling.jitter;
    function_1d = scene.transfer_function;
    function_2d = scene.transfer_function_2d;
    switch (scene.filter) {
    case Filter::nearest: filter_kind = cpu::FilterKind::nearest; break;
    case Filter::trilinear: filter_kind = cpu::FilterKind::trilinear; break;
    case Filter::tricubic_bspline:
        filter_kind = cpu::FilterKind::cubic;
        cubic = &cpu::bspline_kernel;
        break;
    case Filter::catmull_rom:
        filter_kind = cpu::FilterKind::cubic;
        cubic = &cpu::catmull_rom_kernel;
        break;
    }

    step_world = checked_step_world(plan.step);

    using Clock = std::chrono::steady_clock;
    auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
    auto stage = Clock::now();
    auto record = [&](std::string name, std::uint64_t bytes) {
        stages.push_back({std::move(name), since(stage), bytes, false});
        stage = Clock::now();
    };
    statistics = volume->statistics();
    const double value_min = statistics.min, value_max = statistics.max;
    record("value_range", 0);
    if (volume->type() == ScalarType::uint16 || volume->type() == ScalarType::int16) {
        converted_voxels.resize(volume->voxel_count());
        for (std::size_t n = 0; n < converted_voxels.size(); ++n)
            converted_voxels[n] = static_cast<float>(volume->value(n));
        record("float_conversion", converted_voxels.size() * sizeof(float));
    }
    if (plan.gradients) {
        gradients = compute_gradients(*volume, scene.gradient);
        for (const glm::vec3& g : gradients) max_gradient_magnitude = std::max(max_gradient_magnitude, glm::length(g));
        setup_breakdown.gradients = since(stage);
        record("gradients", gradients.size() * sizeof(glm::vec3));
    }
    stage = Clock::now();
    const bool integer_data = volume->type() != ScalarType::float32;
    const std::size_t entries = ClassificationTable::recommended_entries(value_min, value_max, integer_data);
    const double unit = function_1d.opacity_unit_distance;
    // A table for a step of one opacity unit distance holds the uncorrected opacity: what pre-classification
    // interpolates and what the light volume's extinction comes from.
    if (pre_classified() || plan.light_volume) {
        if (function_2d) base_table_2d.emplace(*function_2d, value_min, value_max, max_gradient_magnitude, unit, unit);
        else base_table_1d.emplace(function_1d, value_min, value_max, unit, entries);
    }
    switch (classification) {
    case Classification::post:
        if (function_2d)
            table_2d.emplace(*function_2d, value_min, value_max, max_gradient_magnitude, step_world, unit);
        // MIP classifies one value per ray: the transfer function's own opacity, not one for a step.
        else table_1d.emplace(function_1d, value_min, value_max, optics == Optics::maximum_intensity ? unit : step_world,
                              entries);
        break;
    case Classification::preintegrated:
        preintegration.emplace(function_1d, value_min, value_max, step_world, scene.preintegration.resolution);
        break;
    case Classification::pre:
    case Classification::pre_grey: opacity_ratio = cpu::OpacityRatio(step_world / unit); break;
    }
    setup_breakdown.tables = since(stage);
    if (preintegration) {
        const std::uint64_t r = preintegration->resolution();
        record("preintegration_table", r * r * sizeof(glm::vec4));
    } else {
        std::uint64_t bytes = 0;
        // Each 1D entry: its RGBA and the running count of opaque entries (ClassificationTable).
        if (table_1d) bytes += table_1d->size() * (sizeof(glm::vec4) + sizeof(std::uint32_t));
        if (table_2d) bytes += table_2d->value_entries() * table_2d->gradient_entries() * sizeof(glm::vec4);
        if (base_table_1d) bytes += base_table_1d->size() * (sizeof(glm::vec4) + sizeof(std::uint32_t));
        if (base_table_2d) bytes += base_table_2d->value_entries() * base_table_2d->gradient_entries() * sizeof(glm::vec4);
        record("classification_table", bytes);
    }
    if (plan.light_volume && !plan.light_volume_per_frame) {
        light_volume = build_light_volume(scene.shading->in_frame_of(*volume).light_direction);
        record("light_volume", light_volume->bytes());
    }
    if (pre_classified() && !needs_per_frame_preclassification()) {
        preclassified = cpu::preclassify(*this, nullptr, shadows && light_volume ? &*light_volume : nullptr);
        setup_breakdown.preclassification = since(stage);
        record("preclassification", preclassified->rgba.size() * sizeof(glm::vec4) +
                                        preclassified->grey.size() * sizeof(glm::vec2));
    }

    if (plan.macrocells) {
        const int behind = filter_kind == cpu::FilterKind::cubic ? 1 : 0;
        const int reach = filter_kind == cpu::FilterKind::cubic ? 2 : 1;
        const bool overshoot = cubic == &cpu::catmull_rom_kernel;
        if (pre_classified()) {
            // Opacity is fixed per voxel: a cell is empty when every voxel its samples can read is transparent.
            macrocells = cpu::MacrocellGrid(
                grid, [this](std::size_t n) { return base_classification(n).a; },
                [](std::size_t) { return 0.0f; }, false, behind, reach);
            macrocells.classify([](const cpu::CellRange& range) { return !(range.value_max > 0.0f); });
        } else {
            const bool by_gradient = function_2d.has_value();
            auto gradient_magnitude = [this](std::size_t n) { return glm::length(gradients[n]); };
            if (volume->type() == ScalarType::uint8) {
                const std::uint8_t* voxels = volume->data<std::uint8_t>().data();
                macrocells = cpu::MacrocellGrid(grid, [voxels](std::size_t n) { return float(voxels[n]); },
                                                gradient_magnitude, by_gradient, behind, reach);
            } else {
                const float* voxels = float_voxels();
                macrocells = cpu::MacrocellGrid(grid, [voxels](std::size_t n) { return voxels[n]; },
                                                gradient_magnitude, by_gradient, behind, reach);
            }
            macrocells.classify([&](cpu::CellRange range) {
                if (overshoot) range = widen_for_overshoot(range);
                if (table_2d) return table_2d->transparent_over(range.value_min, range.value_max, 0.0f,
                                                                range.gradient_max);
                if (preintegration) return preintegration->transparent_over(range.value_min, range.value_max);
                return table_1d->transparent_over(range.value_min, range.value_max);
            });
        }
    }
    if (plan.macrocells) {
        setup_breakdown.macrocells = since(stage);
        record("macrocells", macrocells.bytes());
    }
    setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace volren
