#pragma once
// A scene: what to render and how (docs/scene-format.md). Read from a scene file by scene_file.h, written by
// scene_writer.h.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include <volren/core/camera.h>
#include <volren/core/cut_region.h>
#include <volren/core/generators.h>
#include <volren/core/gradient.h>
#include <volren/core/gradient_opacity.h>
#include <volren/core/phong_shading.h>
#include <volren/core/render_settings.h>
#include <volren/core/renderer_kind.h>
#include <volren/core/transfer_function.h>
#include <volren/core/transfer_function_2d.h>
#include <volren/core/volume.h>
#include <volren/core/volume_io.h>

namespace volren {

class BrickedVolume;  // bricked_volume.h

struct VolumeFromFile {
    std::filesystem::path path;
    int time_frame = -1;  ///< "time": the frame of a time series (LoadOptions::time_frame); -1 when not given
    /// "series": the SeriesInstanceUID to read from a DICOM directory holding several ("" : its only series).
    std::string series;
};
struct VolumeFromGenerator {
    std::string name;
    GeneratorOptions options;
};
using VolumeSource = std::variant<VolumeFromFile, RawVolumeDescription, VolumeFromGenerator>;

using CameraSetting = std::variant<Camera, OrbitView>;

struct Scene {
    std::filesystem::path source;  ///< the scene file ("" for a scene parsed from a string without one)
    VolumeSource volume_source;
    std::shared_ptr<const Volume> volume;  ///< null until load_scene_volume(), and for a volume read in place
    /// Set instead of volume for a volume read in place, brick by brick, from its file (bricked_volume.h): one
    /// whose voxels exceed the memory budget (or LoadOptions::read_in_place asks for it) and whose file keeps them
    /// uncompressed (voxel_file.h). The CPU renderer renders it within the budget.
    std::shared_ptr<const BrickedVolume> bricked_volume;
    TransferFunction1D transfer_function;  ///< "type": "1d"
    /// "type": "isovalue_contours", "region_boundaries" or "2d"; when set it classifies instead of transfer_function.
    std::optional<TransferFunction2D> transfer_function_2d;
    /// "gradient_opacity": scales each sample's opacity by a function of its gradient magnitude
    /// (gradient_opacity.h); with a 1d transfer function and the compositing optics only.
    std::optional<GradientOpacity> gradient_opacity;
    Classification classification = Classification::post;
    Optics optics = Optics::emission_absorption;
    Isosurfaces isosurfaces;                             ///< "isosurface", with optics isosurface
    std::optional<AverageIntensityRange> average_range;  ///< "average_intensity", with optics average_intensity
    std::optional<Shadows> shadows;                      ///< nullopt: no shadows (the default)
    std::optional<PhongShading> shading;                 ///< nullopt: "shading": "none"
    GradientOperator gradient = GradientOperator::central;
    Filter filter = Filter::trilinear;
    Sampling sampling;
    /// "sampling": {"max_error": ...}, an error budget instead of a step: the render plan chooses the step (and post
    /// or pre-integration) that the calibrated model expects to keep the image's RMSE within it
    /// (include/volren/core/sampling_budget.h). When set, `sampling.step` was not given and the plan's step replaces
    /// it.
    std::optional<double> sampling_max_error;
    Preintegration preintegration;
    /// "crop" and "clip_planes": the part of the volume that is rendered (cut_region.h); empty: all of it.
    CutRegion cut;
    GlOptions gl;
    CameraSetting camera = OrbitView{};
    ImageSettings image;
    RendererKind renderer = RendererKind::cpu;  ///< "renderer" in the file
};

/// Loads (or generates) the volume a scene names.
Volume load_scene_volume(const VolumeSource& source, const LoadOptions& load_options = {});
/// Sets scene.volume, or scene.bricked_volume for a file whose uncompressed voxels exceed
/// load_options.max_memory_bytes (or with load_options.read_in_place): bricks of brick_size voxels for the scene's
/// filter and gradient operator, cached within the budget.
void load_scene_volume_into(Scene& scene, const LoadOptions& load_options = {});

/// The voxel grid of the scene's volume, in memory or read in place; throws volren::Error when neither is loaded.
const VolumeGrid& volume_grid(const Scene& scene);
ScalarType volume_type(const Scene& scene);
/// Volume::statistics() of the volume in memory, or the bricked volume's (measured once, when it was opened).
VolumeStatistics volume_statistics(const Scene& scene);

/// The scene's camera as an explicit camera (the orbit form fitted to the loaded volume's bounds).
/// Requires scene.volume for the orbit form.
Camera resolve_camera(const Scene& scene);

}  // namespace volren
