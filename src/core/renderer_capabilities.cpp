#include <volren/core/bricked_volume.h>
#include <volren/core/renderer_capabilities.h>

#include <iomanip>
#include <sstream>
#include <string>

#include <volren/core/error.h>
#include <volren/core/ray_sampling.h>
#include <volren/core/scene.h>

namespace volren {

namespace {

// Built by appending: GCC 12 warns (-Wrestrict, a false positive) on "'" + std::string(name) + "'".
std::string quoted(std::string_view name) {
    std::string text(1, '\'');
    text.append(name);
    text.push_back('\'');
    return text;
}

// Combinations of optical model, classification, transfer function and sampling that have no meaning on any
// renderer.
std::optional<UnsupportedSetting> unsupported_anywhere(const Scene& scene) {
    if (scene.classification == Classification::preintegrated && scene.transfer_function_2d)
        return UnsupportedSetting{"classification",
                                  "preintegrated needs a 1d transfer function (the table is over two scalars)"};
    // The isosurface march keeps one bit per value and room for 16 hits (the parser's limit, for scenes built in
    // code too).
    if (scene.optics == Optics::isosurface &&
        (scene.isosurfaces.values.empty() || scene.isosurfaces.values.size() > 16))
        return UnsupportedSetting{"isosurface.values",
                                  "needs 1 to 16 values, not " + std::to_string(scene.isosurfaces.values.size())};
    if (scene.gradient_opacity) {
        const std::string key = "gradient_opacity";
        if (scene.transfer_function_2d)
            return UnsupportedSetting{key,
                                      "needs a 1d transfer function (a 2D one already classifies by gradient "
                                      "magnitude: put the dependence there)"};
        if (scene.classification == Classification::preintegrated)
            return UnsupportedSetting{key,
                                      "is not available with classification preintegrated (its table integrates "
                                      "value pairs, not the gradient between them; use post, pre or pre_grey)"};
        if (scene.optics != Optics::emission_absorption && scene.optics != Optics::absorption &&
            scene.optics != Optics::emission)
            return UnsupportedSetting{key, "scales the opacity of composited samples: optics " +
                                               std::string(to_string(scene.optics)) +
                                               " does not composite (use emission_absorption, absorption or "
                                               "emission)"};
    }
    if (reads_unit_distance_opacity(scene.optics)) {
        const std::string mode(to_string(scene.optics));
        if (scene.classification != Classification::post)
            return UnsupportedSetting{"optics", mode +
                                                    " reads the scalar along the ray: it needs classification post, "
                                                    "not " +
                                                    std::string(to_string(scene.classification))};
        if (scene.transfer_function_2d)
            return UnsupportedSetting{"optics", mode + " classifies scalars: it needs a 1d transfer function"};
        if (scene.shadows) return UnsupportedSetting{"shadows", mode + " is not shadowed (use emission_absorption)"};
    }
    if (scene.optics == Optics::emission && scene.classification == Classification::preintegrated)
        return UnsupportedSetting{"optics",
                                  "emission with classification preintegrated: the pre-integration table "
                                  "integrates emission with absorption (use post)"};
    if (scene.shadows && (scene.optics == Optics::absorption || scene.optics == Optics::maximum_intensity))
        return UnsupportedSetting{"shadows", std::string(to_string(scene.optics)) + " has no emission to shadow"};
    return std::nullopt;
}

// The error budget chooses the step and, between post and pre-integration, the classification for the CPU
// renderer, which its model was calibrated on (docs/effects.md section 5).
std::optional<UnsupportedSetting> unsupported_max_error(const Scene& scene, RendererKind kind) {
    if (!scene.sampling_max_error) return std::nullopt;
    const std::string key = "sampling.max_error";
    if (kind != RendererKind::cpu)
        return UnsupportedSetting{
            key, "is calibrated for renderer cpu only, not " + std::string(to_string(kind)) + " (give a 'step')"};
    if (reads_unit_distance_opacity(scene.optics))
        return UnsupportedSetting{key, std::string(to_string(scene.optics)) +
                                           " is not the model's emission-absorption integral (give a 'step')"};
    if (scene.classification == Classification::pre || scene.classification == Classification::pre_grey)
        return UnsupportedSetting{key, "chooses between post and preintegrated, not classification " +
                                           std::string(to_string(scene.classification)) + " (give a 'step')"};
    if (scene.gradient_opacity)
        return UnsupportedSetting{key, "was calibrated without gradient opacity (give a 'step')"};
    return std::nullopt;
}

// The slicing renderers sample through the texture units, which filter nearest or trilinear only.
std::optional<UnsupportedSetting> unsupported_by_texture_filter(const Scene& scene, RendererKind kind) {
    if (scene.filter == Filter::nearest || scene.filter == Filter::trilinear) return std::nullopt;
    return UnsupportedSetting{"filter", quoted(to_string(scene.filter)) + " is not available in " +
                                            std::string(to_string(kind)) +
                                            " (its texture units filter nearest or trilinear)"};
}

std::optional<UnsupportedSetting> unsupported_by(const Scene& scene, RendererKind kind) {
    // The slicers blend each slice on its own: a crossing between two samples of one ray is beyond them.
    if ((kind == RendererKind::gl2d || kind == RendererKind::gl3d) && scene.optics == Optics::isosurface)
        return UnsupportedSetting{"optics", "'isosurface' is not available in " + std::string(to_string(kind)) +
                                                " (its slices are blended one by one; the crossing between two "
                                                "samples of a ray needs renderer cpu or glray)"};
    switch (kind) {
    case RendererKind::cpu: return std::nullopt;  // every pipeline, filter, optical model and shadows
    case RendererKind::gl2d:
        if (auto filter = unsupported_by_texture_filter(scene, kind)) return filter;
        // The thesis's 2D-texture pipeline (section 6.2): post-classification of one scalar per slice.
        if (scene.classification != Classification::post)
            return UnsupportedSetting{"classification", quoted(to_string(scene.classification)) +
                                                            " is not available in gl2d, which supports "
                                                            "post-classification with a 1d transfer function only "
                                                            "(as in the thesis)"};
        if (scene.transfer_function_2d)
            return UnsupportedSetting{"transfer_function",
                                      "gl2d supports post-classification with a 1d transfer "
                                      "function only (as in the thesis)"};
        if (scene.shadows)
            return UnsupportedSetting{"shadows",
                                      "not available in gl2d: half-angle slicing needs slices at any "
                                      "angle, not axis stacks (use cpu, gl3d or glray)"};
        return std::nullopt;
    case RendererKind::gl3d:
        if (auto filter = unsupported_by_texture_filter(scene, kind)) return filter;
        if (scene.classification != Classification::post && scene.classification != Classification::preintegrated)
            return UnsupportedSetting{"classification", quoted(to_string(scene.classification)) +
                                                            " is not available in gl3d (use post or preintegrated)"};
        return std::nullopt;
    case RendererKind::glray:
        if (scene.classification != Classification::post && scene.classification != Classification::preintegrated)
            return UnsupportedSetting{"classification", quoted(to_string(scene.classification)) +
                                                            " is not available in glray, which classifies every "
                                                            "sample (use post or preintegrated)"};
        if (scene.filter == Filter::catmull_rom)
            return UnsupportedSetting{"filter",
                                      "'catmull_rom' is not available in glray (use nearest, trilinear or "
                                      "tricubic_bspline)"};
        // The models other than emission-absorption and the blend modes are the slicers' and the CPU's.
        if (scene.optics == Optics::absorption || scene.optics == Optics::emission)
            return UnsupportedSetting{"optics", quoted(to_string(scene.optics)) +
                                                    " is not available in glray (use emission_absorption or a blend "
                                                    "mode, or renderer cpu, gl2d or gl3d)"};
        return std::nullopt;
    }
    return std::nullopt;
}

// A volume read in place (larger than the memory budget: scene.h) renders on the CPU, which reads it brick by
// brick; what needs a per-voxel array of the whole volume (pre-classified colours, the light volume, the
// gradient-magnitude ranges of a 2D transfer function, the error budget's probe) is not in the bricked path yet.
std::optional<UnsupportedSetting> unsupported_in_place(const Scene& scene, RendererKind kind) {
    if (!scene.bricked_volume) return std::nullopt;
    const std::string why = "a volume read in place (over the memory budget) ";
    if (kind != RendererKind::cpu)
        return UnsupportedSetting{"renderer", why + "renders on renderer cpu only, not " +
                                                  std::string(to_string(kind)) + " (or raise --max-memory)"};
    if (scene.classification == Classification::pre || scene.classification == Classification::pre_grey)
        return UnsupportedSetting{"classification", why +
                                                        "is classified per sample: use post or preintegrated, "
                                                        "not " +
                                                        std::string(to_string(scene.classification))};
    if (scene.transfer_function_2d)
        return UnsupportedSetting{"transfer_function", why + "takes a 1d transfer function"};
    if (scene.gradient_opacity)
        return UnsupportedSetting{"gradient_opacity", why +
                                                          "has no gradient-magnitude bound yet (the gradient "
                                                          "opacity table spans the volume's largest gradient)"};
    if (scene.shadows) return UnsupportedSetting{"shadows", why + "has no light volume yet (or raise --max-memory)"};
    if (scene.sampling_max_error)
        return UnsupportedSetting{"sampling.max_error", why +
                                                            "takes a 'step' (the error model probes the whole "
                                                            "volume)"};
    return std::nullopt;
}

// With the volume loaded, the step against it (ray_sampling.h): the slicing renderers build a polygon per slice
// (gl2d only with interpolated slices, else one per voxel layer); sampling.max_error chooses its own step.
std::optional<UnsupportedSetting> unsupported_step(const Scene& scene, RendererKind kind) {
    if ((!scene.volume && !scene.bricked_volume) || scene.sampling_max_error) return std::nullopt;
    const bool slices_per_step =
        kind == RendererKind::gl3d || (kind == RendererKind::gl2d && scene.gl.interpolate_slices);
    const VolumeGrid& grid = volume_grid(scene);
    const auto problem = slices_per_step ? step_problem(grid, scene.sampling.step, max_slices_per_frame, "slices")
                                         : step_problem(grid, scene.sampling.step);
    if (!problem) return std::nullopt;
    return UnsupportedSetting{"sampling.step", *problem};
}

// A crop box that misses the volume leaves nothing to render: an error, not an image of the background alone.
std::optional<UnsupportedSetting> unsupported_cut(const Scene& scene) {
    if (!scene.cut.crop || (!scene.volume && !scene.bricked_volume)) return std::nullopt;
    if (crop_overlaps(*scene.cut.crop, volume_grid(scene))) return std::nullopt;
    const VolumeGrid& grid = volume_grid(scene);
    auto point = [](const glm::dvec3& p) {
        std::ostringstream out;
        out << std::setprecision(6) << "[" << p.x << ", " << p.y << ", " << p.z << "]";
        return out.str();
    };
    return UnsupportedSetting{"crop", "the box " + point(scene.cut.crop->min) + " .. " + point(scene.cut.crop->max) +
                                          " does not overlap the volume's bounds " + point(grid.world_bounds_min()) +
                                          " .. " + point(grid.world_bounds_max())};
}

}  // namespace

std::optional<UnsupportedSetting> unsupported_setting(const Scene& scene, RendererKind kind) {
    if (auto anywhere = unsupported_anywhere(scene)) return anywhere;
    if (auto max_error = unsupported_max_error(scene, kind)) return max_error;
    if (auto renderer = unsupported_by(scene, kind)) return renderer;
    if (auto in_place = unsupported_in_place(scene, kind)) return in_place;
    if (auto cut = unsupported_cut(scene)) return cut;
    return unsupported_step(scene, kind);
}

void require_supported(const Scene& scene, RendererKind kind) {
    if (const auto unsupported = unsupported_setting(scene, kind)) throw Error(unsupported->message());
}

}  // namespace volren
