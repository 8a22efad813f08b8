#include "raycaster_data.h"

#include "packet_march.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include <volren/core/error.h>
#include <volren/core/gradient.h>
#include <volren/core/ray_sampling.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/core/stopwatch.h>

#include "preclassification.h"

namespace volren {

namespace {

// Catmull-Rom's weights sum to 1 but reach an absolute sum of 1.25 per axis: a reconstruction can leave the
// voxel range by up to 1.25^3 times its half-width around the midpoint.
constexpr float catmull_rom_overshoot = 1.25f * 1.25f * 1.25f;

cpu::CellRange widen_for_overshoot(cpu::CellRange range) {
    const float mid = 0.5f * (range.value_min + range.value_max);
    const float half = 0.5f * (range.value_max - range.value_min) * catmull_rom_overshoot;
    return {mid - half, mid + half, range.gradient_max * catmull_rom_overshoot};
}

}  // namespace

glm::vec4 CpuRaycasterData::base_classification(std::size_t n) const {
    const double value = volume->value(n);
    if (!std::isfinite(value)) return glm::vec4(0.0f);
    if (base_table_2d) return base_table_2d->lookup(static_cast<float>(value), glm::length(gradients()[n]));
    glm::vec4 entry = base_table_1d->lookup(static_cast<float>(value));
    if (gradient_opacity) entry.a = opacity_over(entry.a, gradient_opacity->lookup(glm::length(gradients()[n])));
    return entry;
}

cpu::LightVolume CpuRaycasterData::build_light_volume(const glm::dvec3& to_light) const {
    // Extinction per world unit from the opacity of a slab one opacity unit distance thick (Max 1995:
    // alpha = 1 - exp(-sigma * d)); an opaque voxel is capped so that its depth stays finite.
    const float inverse_unit = static_cast<float>(1.0 / scene.transfer_function.opacity_unit_distance);
    auto extinction_of = [inverse_unit](float alpha) {
        return -std::log1p(-std::min(alpha, 1.0f - 1e-6f)) * inverse_unit;
    };
    // Cut-away material casts no shadow: a voxel outside the cut (tested at its centre, the light volume's
    // resolution) has no extinction.
    const glm::ivec3 dims = grid.dims;
    auto inside_cut = [&](std::size_t n) {
        const std::size_t row = static_cast<std::size_t>(dims.x);
        const glm::dvec3 p(static_cast<double>(n % row), static_cast<double>((n / row) % dims.y),
                           static_cast<double>(n / (row * dims.y)));
        return std::all_of(cut.begin(), cut.end(), [&](const HalfSpace& h) { return h.signed_value(p) >= 0.0; });
    };
    auto build = [&](const auto& extinction) {
        if (cut.empty()) return cpu::LightVolume(grid, spacing, to_light, light_stride, extinction);
        return cpu::LightVolume(grid, spacing, to_light, light_stride,
                                [&](std::size_t n) { return inside_cut(n) ? extinction(n) : 0.0f; });
    };
    // 1D functions read the voxels directly (no per-voxel type switch); NaN/Inf voxels are transparent. With
    // gradient opacity, base_classification modulates each voxel's opacity: its extinction is the function's times
    // the factor (gradient_opacity.h), up to the cap above.
    if (base_table_1d && !gradient_opacity && volume->type() == ScalarType::uint8) {
        const std::uint8_t* voxels = volume->data<std::uint8_t>().data();
        return build(
            [&](std::size_t n) { return extinction_of(base_table_1d->lookup(static_cast<float>(voxels[n])).a); });
    }
    if (base_table_1d && !gradient_opacity) {
        const float* voxels = float_voxels();
        return build([&](std::size_t n) {
            return std::isfinite(voxels[n]) ? extinction_of(base_table_1d->lookup(voxels[n]).a) : 0.0f;
        });
    }
    return build([&](std::size_t n) { return extinction_of(base_classification(n).a); });
}

void CpuRaycasterData::set_sampling(double step_voxels, double early_termination_threshold) {
    if (classification != Classification::post || optics == Optics::maximum_intensity)
        throw Error("sampling: only a post-classified emissive or absorbing scene can be re-sampled");
    step_world = checked_step_world(*volume_grid, step_voxels);
    early_termination = termination_threshold(early_termination_threshold);
    tables->set_step(step_world);
    point_at_tables();
    plan.step = step_voxels;
    plan.early_termination = early_termination_threshold;
}

CpuRaycasterData::CpuRaycasterData(const Scene& scene_to_render, const StageForcing& stage_forcing)
    : scene(scene_to_render), forcing(stage_forcing) {
    const auto start = Clock::now();
    if (!scene.volume && !scene.bricked_volume) throw Error("cpu renderer: the scene's volume is not loaded");
    // Scenes built in code skip the parser, which refuses what the kernels cannot render.
    require_supported(scene, RendererKind::cpu);
    plan = make_render_plan(scene, forcing);
    optics = scene.optics;
    shadows = scene.shadows.has_value();
    light_stride = scene.shadows ? scene.shadows->stride() : 1;
    volume = scene.volume;
    bricks = scene.bricked_volume;
    volume_grid = &volren::volume_grid(scene);
    grid = cpu::SampleGrid(volume_grid->dims());
    spacing = volume_grid->spacing();
    origin = volume_grid->origin();
    classification = plan.classification;
    // Rays march in the grid's frame.
    if (plan.shading && scene.shading) shading = scene.shading->in_frame_of(*volume_grid);
    early_termination = termination_threshold(plan.early_termination);
    jitter = scene.sampling.jitter;
    cut = index_space_half_spaces(scene.cut, *volume_grid);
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
    step_world = checked_step_world(*volume_grid, plan.step);
    prepare_volume();
    prepare_classification();
    kernel = cpu::choose_kernel(*this, shadows, forcing.scalar_kernel);
    setup_seconds = seconds_since(start);
}

void CpuRaycasterData::prepare_volume() {
    if (bricks) {
        // The scene's bricks were made for its filter and gradient operator; a forced filter or operator (the
        // sampling pilot, a test) needs its own ghosts: bricks of the same file for them.
        const BrickSpec& spec = bricks->spec();
        const bool fits = spec.filter == scene.filter && (!plan.gradients || spec.gradients == scene.gradient);
        if (!fits) {
            if (!bricks->file())
                throw Error("cpu renderer: the scene's bricks were made for another filter or gradient operator");
            const auto start = Clock::now();
            bricks = std::make_shared<const BrickedVolume>(
                bricks->file(), BrickSpec{spec.brick_size, scene.filter, scene.gradient}, bricks->budget_bytes());
            volume_stages = {{"bricks", seconds_since(start), 0, false}};
        }
        volume_grid = &bricks->grid();
        return;
    }
    prepared.emplace(volume);
    if (plan.gradients) prepared->prepare_gradients(scene.gradient);
    setup_breakdown.gradients = prepared->gradient_seconds();
    volume_stages = prepared->stages();
}

void CpuRaycasterData::point_at_tables() {
    table_1d = tables->table_1d() ? &*tables->table_1d() : nullptr;
    table_2d = tables->table_2d() ? &*tables->table_2d() : nullptr;
    preintegration = tables->preintegration() ? &*tables->preintegration() : nullptr;
    base_table_1d = tables->base_table_1d() ? &*tables->base_table_1d() : nullptr;
    base_table_2d = tables->base_table_2d() ? &*tables->base_table_2d() : nullptr;
    gradient_opacity = tables->gradient_opacity_table() ? &*tables->gradient_opacity_table() : nullptr;
    opacity_ratio = cpu::OpacityRatio(tables->opacity_step_ratio());
}

void CpuRaycasterData::prepare_classification() {
    classification_stages.clear();
    auto stage = Clock::now();
    auto record = [&](std::string name, std::uint64_t bytes) {
        classification_stages.push_back({std::move(name), seconds_since(stage), bytes, false});
        stage = Clock::now();
    };
    const ClassificationTableSpec spec{classification, optics, pre_classified() || plan.light_volume,
                                       scene.preintegration.resolution};
    // A bricked volume's range was measured when it was opened; it takes 1D transfer functions only, so no
    // gradient magnitude bounds a table.
    const VolumeStatistics& statistics = bricks ? bricks->statistics() : prepared->statistics();
    const ClassificationDomain domain{statistics.min, statistics.max,
                                      (bricks ? bricks->type() : volume->type()) != ScalarType::float32,
                                      bricks ? 0.0f : prepared->max_gradient_magnitude()};
    tables.emplace(scene.transfer_function, scene.transfer_function_2d, scene.gradient_opacity, spec, domain,
                   step_world);
    point_at_tables();
    setup_breakdown.tables = seconds_since(stage);
    // Gradient opacity's table is built with the others and reported apart, as the plan lists it.
    const double gradient_opacity_seconds = tables->gradient_opacity_seconds();
    classification_stages.push_back({preintegration ? "preintegration_table" : "classification_table",
                                     seconds_since(stage) - gradient_opacity_seconds,
                                     tables->bytes() - tables->gradient_opacity_bytes(), false});
    if (gradient_opacity)
        classification_stages.push_back(
            {"gradient_opacity_table", gradient_opacity_seconds, tables->gradient_opacity_bytes(), false});
    stage = Clock::now();

    light_volume.reset();
    if (plan.light_volume && !plan.light_volume_per_frame) {
        light_volume = build_light_volume(scene.shading->in_frame_of(*volume_grid).light_direction);
        record("light_volume", light_volume->bytes());
    }
    preclassified.reset();
    setup_breakdown.preclassification = 0.0;
    if (pre_classified() && !needs_per_frame_preclassification()) {
        preclassified = cpu::preclassify(*this, nullptr, shadows && light_volume ? &*light_volume : nullptr);
        setup_breakdown.preclassification = seconds_since(stage);
        record("preclassification",
               preclassified->rgba.size() * sizeof(glm::vec4) + preclassified->grey.size() * sizeof(glm::vec2));
    }

    macrocells = cpu::MacrocellGrid();
    setup_breakdown.macrocells = 0.0;
    if (plan.macrocells) {
        // The voxels a filter reads around a sample's lower corner (bricked_volume.h, the one definition).
        const GhostWidth support = filter_support(scene.filter);
        const bool overshoot = cubic == &cpu::catmull_rom_kernel;
        if (pre_classified()) {
            // Opacity is fixed per voxel: a cell is empty when every voxel its samples can read is transparent.
            macrocells = cpu::MacrocellGrid(
                grid, [this](std::size_t n) { return base_classification(n).a; }, [](std::size_t) { return 0.0f; },
                false, support.before, support.after);
            macrocells.classify([](const cpu::CellRange& range) { return !(range.value_max > 0.0f); });
        } else {
            if (bricks) {
                macrocells = cpu::MacrocellGrid(grid, *bricks);  // ranges measured when the file was opened
            } else {
                const bool by_gradient = scene.transfer_function_2d.has_value() || scene.gradient_opacity.has_value();
                auto gradient_magnitude = [this](std::size_t n) { return glm::length(gradients()[n]); };
                if (volume->type() == ScalarType::uint8) {
                    const std::uint8_t* voxels = volume->data<std::uint8_t>().data();
                    macrocells = cpu::MacrocellGrid(
                        grid, [voxels](std::size_t n) { return float(voxels[n]); }, gradient_magnitude, by_gradient,
                        support.before, support.after);
                } else {
                    const float* voxels = float_voxels();
                    macrocells = cpu::MacrocellGrid(
                        grid, [voxels](std::size_t n) { return voxels[n]; }, gradient_magnitude, by_gradient,
                        support.before, support.after);
                }
            }
            macrocells.classify([&](cpu::CellRange range) {
                if (overshoot) range = widen_for_overshoot(range);
                if (optics == Optics::isosurface) {
                    // Empty: no value of the cell's range is an isosurface value (march_isosurfaces).
                    const auto& values = scene.isosurfaces.values;
                    return std::none_of(values.begin(), values.end(), [&](double v) {
                        const float iso = static_cast<float>(v);
                        return iso >= range.value_min && iso <= range.value_max;
                    });
                }
                if (table_2d)
                    return table_2d->transparent_over(range.value_min, range.value_max, 0.0f, range.gradient_max);
                if (preintegration) return preintegration->transparent_over(range.value_min, range.value_max);
                // Gradient opacity 0 over every magnitude the cell's samples can have is transparent as well.
                if (gradient_opacity && gradient_opacity->zero_over(0.0f, range.gradient_max)) return true;
                return table_1d->transparent_over(range.value_min, range.value_max);
            });
        }
        setup_breakdown.macrocells = seconds_since(stage);
        record("macrocells", macrocells.bytes());
    }
    stages = volume_stages;
    stages.insert(stages.end(), classification_stages.begin(), classification_stages.end());
}

void CpuRaycasterData::set_transfer_functions(const TransferFunction1D& function,
                                              const std::optional<TransferFunction2D>& function_2d_now,
                                              const std::optional<GradientOpacity>& gradient_opacity) {
    const auto start = Clock::now();
    Scene edited = scene;
    edited.transfer_function = function;
    edited.transfer_function_2d = function_2d_now;
    edited.gradient_opacity = gradient_opacity;
    require_supported(edited, RendererKind::cpu);
    RenderPlan edited_plan = make_render_plan(edited, forcing);
    scene = std::move(edited);
    plan = std::move(edited_plan);
    // What the plan decides from the transfer function: shading (an emissive model), macrocells (a transparent
    // range), the colour channels; the gradients only where a new plan needs them and the old had none.
    shading.reset();
    if (plan.shading && scene.shading) shading = scene.shading->in_frame_of(*volume_grid);
    if (bricks) prepare_volume();  // bricks with the ghosts the new plan needs (kept when they fit)
    if (!bricks && plan.gradients && !prepared->has_gradients()) {
        prepared->prepare_gradients(scene.gradient);
        setup_breakdown.gradients = prepared->gradient_seconds();
        volume_stages = prepared->stages();
    }
    prepare_classification();
    setup_seconds += seconds_since(start);
}

}  // namespace volren
