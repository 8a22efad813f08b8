#include <volren/core/bricked_volume.h>
#include <volren/core/render_plan.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include <volren/core/classification_table.h>
#include <volren/core/error.h>
#include <volren/core/ray_sampling.h>

namespace volren {

namespace {

constexpr std::uint64_t macrocell_bytes = 13;  // its value/gradient range (3 floats) and empty radius (1 byte)

// The models whose samples are shaded when the scene has shading (isosurface: its hits).
bool emissive(Optics optics) {
    return optics == Optics::emission_absorption || optics == Optics::emission || optics == Optics::isosurface;
}

// Why an optical model is not lit.
std::string unlit_reason(Optics optics) {
    if (classifies_once_per_ray(optics))
        return std::string(to_string(optics)) + " is unlit (one classification per ray)";
    if (optics == Optics::additive) return "additive is unlit (a sum of value x opacity)";
    return std::string(to_string(optics)) + " has no emission to shade";
}

/// True when some data value in the volume's range maps to zero opacity (so a macrocell can be empty).
bool has_transparent_range(const Scene& scene, const VolumeStatistics& statistics) {
    if (scene.transfer_function_2d) return true;  // widgets and contours leave most of the 2D domain transparent
    const bool integer_data = volume_type(scene) != ScalarType::float32;
    const std::size_t entries = ClassificationTable::recommended_entries(statistics.min, statistics.max, integer_data);
    const ClassificationTable table(scene.transfer_function, statistics.min, statistics.max,
                                    scene.transfer_function.opacity_unit_distance, entries);
    for (std::size_t n = 0; n < table.size(); ++n)
        if (!(table.entry(n).a > 0.0f)) return true;
    return false;
}

// One channel where every colour is grey: pre_grey by construction, post with a grey 1D function (Phong's white
// light keeps grey grey). The pre-integration table and pre-classified RGBA stay three channels.
bool grey_colours(const Scene& scene, Classification classification) {
    if (classification == Classification::pre_grey) return true;
    if (classification != Classification::post || scene.transfer_function_2d) return false;
    return scene.transfer_function.is_grey();
}

bool shadows_planned(const Scene& scene, const StageForcing& forcing) {
    return scene.shadows.has_value() || forcing.light_volume;
}

std::string bytes_text(std::uint64_t bytes) {
    std::ostringstream out;
    out << std::fixed << std::setprecision(1);
    if (bytes >= (1u << 20)) out << static_cast<double>(bytes) / (1 << 20) << " MiB";
    else if (bytes >= (1u << 10)) out << static_cast<double>(bytes) / (1 << 10) << " KiB";
    else out << std::setprecision(0) << static_cast<double>(bytes) << " B";
    return out.str();
}

}  // namespace

const PlannedStage* RenderPlan::stage(std::string_view name) const {
    for (const PlannedStage& s : stages)
        if (s.name == name) return &s;
    return nullptr;
}

RenderPlan make_render_plan(const Scene& scene, const StageForcing& forcing) {
    if (!scene.volume && !scene.bricked_volume) throw Error("render plan: the scene's volume is not loaded");
    const VolumeGrid& volume = volume_grid(scene);
    const ScalarType type = volume_type(scene);
    const BrickedVolume* bricks = scene.bricked_volume.get();
    const std::uint64_t voxels = volume.voxel_count();
    const VolumeStatistics statistics = volume_statistics(scene);
    RenderPlan plan;
    plan.classification = scene.classification;
    plan.step = scene.sampling.step;
    plan.step_reason = "the scene's sampling.step";
    plan.early_termination = scene.sampling.early_termination;
    if (scene.sampling_max_error) {
        plan.sampling_choice = choose_sampling(scene);
        plan.step = plan.sampling_choice->step;
        plan.early_termination = plan.sampling_choice->early_termination;
        plan.classification = plan.sampling_choice->classification;
        plan.step_reason = "chosen for sampling.max_error";
    }
    const bool pre = plan.classification == Classification::pre || plan.classification == Classification::pre_grey;
    const bool headlight = !scene.shading || scene.shading->headlight;
    auto add = [&plan](std::string name, bool runs, std::string why, std::uint64_t bytes, bool per_frame = false) {
        plan.stages.push_back({std::move(name), runs, per_frame && runs, std::move(why), runs ? bytes : 0});
    };

    if (bricks) {
        const BrickLayout& layout = bricks->layout();
        add("load", true,
            "read in place (" + std::string(to_string(type)) + "), in bricks of " + std::to_string(layout.brick_size) +
                "^3 voxels and ghosts " + std::to_string(layout.ghost.before) + "/" +
                std::to_string(layout.ghost.after) + ", cached within the memory budget",
            bricks->budget_bytes());
        add("value_range", true, "measured when the file was opened, with the bricks' and macrocells' ranges", 0);
        add("float_conversion", false, "bricks keep the file's type", 0);
    } else {
        add("load", true, "the volume (" + std::string(to_string(type)) + ")", voxels * scalar_size(type));
        add("value_range", true, "the classification tables span the data range", 0);
        const bool converted = type == ScalarType::uint16 || type == ScalarType::int16;
        add("float_conversion", converted,
            converted ? "16-bit voxels are read as float" : "uint8 and float32 voxels are read directly", 4 * voxels);
    }

    // Gradients: for lighting (an emissive model with shading) and for a 2D transfer function.
    const bool lit = scene.shading.has_value() && emissive(scene.optics);
    plan.shading = lit || (forcing.shading && scene.shading.has_value());
    plan.gradients = plan.shading || scene.transfer_function_2d.has_value() || scene.gradient_opacity.has_value() ||
                     forcing.gradients;
    std::string gradient_why;
    if (scene.transfer_function_2d) gradient_why = "the 2D transfer function classifies by gradient magnitude";
    else if (scene.gradient_opacity && plan.shading)
        gradient_why = "Phong shading needs normals, and gradient opacity their magnitude";
    else if (scene.gradient_opacity) gradient_why = "gradient opacity scales each sample's opacity by its magnitude";
    else if (plan.shading) gradient_why = "Phong shading needs normals";
    else if (forcing.gradients) gradient_why = "forced on";
    else if (scene.shading) gradient_why = "not needed: " + unlit_reason(scene.optics);
    else gradient_why = "not needed: unshaded, 1D transfer function";
    if (plan.gradients) gradient_why += " (" + std::string(to_string(scene.gradient)) + " operator)";
    if (plan.gradients && bricks) gradient_why += ", per brick when a ray first reaches it, cached with the bricks";
    add("gradients", plan.gradients, gradient_why, bricks ? 0 : 12 * voxels);

    // The classification table for the step (post), for a unit step (pre, MIP), or the pre-integration table.
    const bool integer_data = type != ScalarType::float32;
    const std::uint64_t entries =
        ClassificationTable::recommended_entries(statistics.min, statistics.max, integer_data);
    if (plan.classification == Classification::preintegrated) {
        add("classification_table", false, "the pre-integration table replaces it", 0);
        const std::uint64_t r = scene.preintegration.resolution;
        add("preintegration_table", true,
            "preintegrated: exact slab integrals for (front, back) pairs, " + std::to_string(r) + "x" +
                std::to_string(r),
            r * r * 16);
    } else {
        std::uint64_t table_bytes = scene.transfer_function_2d ? 256 * 256 * 16 : entries * 20;  // RGBA + opaque count
        // Shadows read the unit-distance table for the light volume's extinction; pre-classification already has it.
        const bool base_table_too = (shadows_planned(scene, forcing)) && !pre;
        if (base_table_too) table_bytes *= 2;
        std::string why = scene.transfer_function_2d ? "2D table (value x gradient magnitude)"
                                                     : std::to_string(entries) + " entries over the data range";
        if (reads_unit_distance_opacity(scene.optics))
            why += ", unit-distance opacity (" + std::string(to_string(scene.optics)) + ")";
        if (base_table_too) why += ", and one at unit distance for the light volume";
        add("classification_table", true, why, table_bytes);
        if (scene.gradient_opacity)
            add("gradient_opacity_table", true,
                std::to_string(gradient_opacity_entries) +
                    " factors over [0, the largest gradient magnitude]; each sample's opacity becomes "
                    "1 - (1 - alpha)^factor",
                gradient_opacity_entries * 4);
        add("preintegration_table", false, "classification " + std::string(to_string(plan.classification)), 0);
    }

    // Pre-classification: once, or per frame when shading or a headlight's shadows depend on the view.
    const bool shadows = scene.shadows.has_value();
    const bool preclassified_per_frame = pre && (plan.shading || (shadows && headlight));
    add("preclassification", pre,
        pre ? std::string(plan.classification == Classification::pre_grey ? "(luminance, alpha)" : "associated RGBA") +
                  " per voxel" + (preclassified_per_frame ? ", per frame: it depends on the view" : ", once")
            : "classification " + std::string(to_string(plan.classification)) + " classifies samples",
        (plan.classification == Classification::pre_grey ? 8 : 16) * voxels, preclassified_per_frame);

    // Macrocells: only worth building where the transfer function leaves some range transparent.
    const glm::ivec3 cells = (volume.dims() + macrocell_size - 1) / macrocell_size;
    const std::uint64_t cell_count = std::uint64_t(cells.x) * cells.y * cells.z;
    std::string macro_why;
    if (!scene.sampling.empty_space_skipping) {
        plan.macrocells = false;
        macro_why = "sampling.empty_space_skipping is off";
    } else if (scene.optics == Optics::isosurface) {
        // A segment whose ends both lie in cells holding none of the values crosses none (cpu and glray skip it).
        plan.macrocells = true;
        macro_why = "cells whose value range holds none of the isosurface values are passed over";
    } else if (reads_unit_distance_opacity(scene.optics)) {
        plan.macrocells = forcing.macrocells;
        macro_why = plan.macrocells ? "forced on"
                                    : "not used: " + std::string(to_string(scene.optics)) +
                                          " reads every sample (a transparent value still counts)";
    } else if (has_transparent_range(scene, statistics)) {
        plan.macrocells = true;
        macro_why = "the transfer function is transparent over part of the data range";
    } else if (scene.gradient_opacity && scene.gradient_opacity->evaluate(0.0) <= 0.0) {
        // A cell whose gradients all stay where the factor is 0 is empty (its largest magnitude is tracked).
        plan.macrocells = true;
        macro_why = "gradient opacity is 0 at low gradient magnitudes (homogeneous regions are transparent)";
    } else {
        plan.macrocells = forcing.macrocells;
        macro_why = plan.macrocells ? "forced on" : "not needed: no data value is fully transparent";
    }
    add("macrocells", plan.macrocells, macro_why, cell_count * macrocell_bytes);

    // The light volume of eq. 3.7.
    plan.light_volume = shadows_planned(scene, forcing);
    plan.light_volume_per_frame = plan.light_volume && headlight;
    const int stride = scene.shadows ? scene.shadows->stride() : 1;
    const glm::ivec3 light_dims = (volume.dims() - 1 + stride - 1) / stride + 1;
    const std::uint64_t light_cells = std::uint64_t(light_dims.x) * light_dims.y * light_dims.z;
    std::string light_why;
    if (shadows)
        light_why = "shadows (" + std::string(to_string(scene.shadows->quality)) + ", " + std::to_string(light_dims.x) +
                    "x" + std::to_string(light_dims.y) + "x" + std::to_string(light_dims.z) + " cells), " +
                    (headlight ? "per frame: a headlight moves with the camera" : "once for the light direction");
    else light_why = forcing.light_volume ? "forced on" : "not needed: no shadows";
    add("light_volume", plan.light_volume, light_why, light_cells * 4, plan.light_volume_per_frame);

    // The sampling pilot (CPU, post classification): the step chosen for max_error is measured, not only modelled.
    const bool pilot = plan.sampling_choice && plan.classification == Classification::post;
    const PilotImageSize pilot_image = sampling_pilot_image(scene.image.width, scene.image.height);
    std::string pilot_why;
    if (pilot)
        pilot_why =
            "sampling.max_error: renders at candidate steps (4 to 1/2 times the model's) and a fine reference on " +
            std::to_string(pilot_image.width) + "x" + std::to_string(pilot_image.height) +
            " rays measure the error (renderer cpu)";
    else if (plan.sampling_choice) pilot_why = "not used: preintegrated keeps the model's step";
    else pilot_why = "not needed: the scene gives sampling.step";
    add("sampling_pilot", pilot, pilot_why,
        pilot ? std::uint64_t(sampling_pilot_steps(plan.sampling_choice->model_step).size() + 1) * pilot_image.width *
                    pilot_image.height * 16
              : 0);

    // Cropping and clipping (cut_region.h): each ray's interval is narrowed to the cut, per ray and frame (a
    // handful of multiply-adds per half-space); samples stay on the uncut lattice.
    const std::size_t half_spaces = (scene.cut.crop ? 6 : 0) + scene.cut.clip_planes.size();
    std::string cut_why = "not needed: no crop or clip_planes";
    if (half_spaces) {
        cut_why = scene.cut.crop ? std::string("crop box") : std::string();
        if (!scene.cut.clip_planes.empty())
            cut_why += (cut_why.empty() ? "" : " and ") + std::to_string(scene.cut.clip_planes.size()) +
                       (scene.cut.clip_planes.size() == 1 ? " clip plane" : " clip planes");
        cut_why += ": each ray's interval cut at " + std::to_string(half_spaces) +
                   " half-spaces, samples on the uncut lattice";
        if (plan.light_volume) cut_why += "; cut-away voxels cast no shadow";
    }
    add("cut", half_spaces > 0, cut_why, 0, true);

    // Shading per sample (post, preintegrated) or per voxel (folded into pre-classification).
    std::string shading_why;
    if (!scene.shading) shading_why = "shading none";
    else if (!plan.shading) shading_why = "not needed: " + unlit_reason(scene.optics);
    else shading_why = pre ? "Phong per voxel, in pre-classification" : "Phong per sample";
    add("shading", plan.shading && !pre, shading_why, 0);

    // Compositing: how many colour channels travel along each ray.
    std::string composite_why;
    switch (scene.optics) {
    case Optics::absorption:
        plan.colour_channels = 0;
        composite_why = "absorption: opacity only, the transfer function's colour is unused";
        break;
    case Optics::maximum_intensity:
    case Optics::minimum_intensity:
    case Optics::average_intensity:
    case Optics::additive: {
        plan.colour_channels = 0;
        const char* what = scene.optics == Optics::maximum_intensity   ? "the largest scalar"
                           : scene.optics == Optics::minimum_intensity ? "the smallest scalar"
                           : scene.optics == Optics::average_intensity
                               ? (scene.average_range ? "the length-weighted mean scalar within its range"
                                                      : "the length-weighted mean scalar")
                               : nullptr;
        composite_why = std::string(to_string(scene.optics)) + ": " +
                        (what ? std::string(what) + ", classified once per ray"
                              : "the integral of normalised value x unit-distance opacity (trapezoidal), grey");
        break;
    }
    case Optics::isosurface:
        plan.colour_channels = 3;
        composite_why = "isosurface: " + std::to_string(scene.isosurfaces.values.size()) +
                        " value(s), each ray's first crossing found by bisection between samples, composited front "
                        "to back";
        break;
    case Optics::emission:
    case Optics::emission_absorption:
        plan.colour_channels = grey_colours(scene, plan.classification) &&
                                       (!forcing.colour_channels || plan.classification == Classification::pre_grey)
                                   ? 1
                                   : 3;
        composite_why = std::string(to_string(scene.optics)) + ": " +
                        (plan.colour_channels == 1 ? "1 colour channel (every colour is grey)" : "3 colour channels");
        if (scene.optics == Optics::emission_absorption) composite_why += " and opacity";
        break;
    }
    add("compositing", true, composite_why, 0);
    return plan;
}

std::string describe(const RenderPlan& plan) {
    std::ostringstream out;
    out << "step: " << plan.step << " voxels (" << plan.step_reason << ")\n";
    out << "classification: " << to_string(plan.classification) << "\n";
    if (plan.sampling_choice)
        out << "sampling: step " << plan.step << " voxels, " << to_string(plan.classification) << ", estimated RMSE "
            << plan.sampling_choice->estimated_error << ", early termination " << plan.early_termination << " ("
            << plan.sampling_choice->reason << ")\n";
    std::uint64_t total = 0;
    for (const PlannedStage& s : plan.stages) {
        out << (s.runs ? "  run   " : "  skip  ") << std::left << std::setw(22) << s.name;
        out << std::right << std::setw(10) << (s.runs ? bytes_text(s.estimated_bytes) : std::string("-"));
        out << (s.per_frame ? "  per frame" : "           ") << "  " << s.why << "\n";
        total += s.estimated_bytes;
    }
    out << "estimated memory: " << bytes_text(total) << "\n";
    return out.str();
}

}  // namespace volren
