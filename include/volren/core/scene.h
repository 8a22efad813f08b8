#pragma once
// A scene: what to render and how, as read from a scene JSON file (docs/scene-format.md).

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include <glm/vec3.hpp>

#include <volren/core/camera.h>
#include <volren/core/generators.h>
#include <volren/core/gradient.h>
#include <volren/core/transfer_function.h>
#include <volren/core/transfer_function_2d.h>
#include <volren/core/volume.h>
#include <volren/core/volume_io.h>

namespace volren {

/// Where the classification happens in the pipeline (docs/pipelines.md).
enum class Classification {
    pre,            ///< Levoy 1988 with Wittenbrink 1998: classify and shade voxels, interpolate associated RGBA
    pre_grey,       ///< as pre with a grey (luminance) colour: two interpolated channels
    post,           ///< interpolate the scalar (and gradient), then classify and shade every sample
    preintegrated,  ///< Engel, Kraus & Ertl 2001: a (front, back) table of exact slab integrals per segment
};

/// How a sample's value is reconstructed from the voxels.
enum class Filter {
    nearest,
    trilinear,
    tricubic_bspline,  ///< cubic B-spline on the voxels as they are (not prefiltered): smooths, does not interpolate
    catmull_rom,       ///< the interpolating Catmull-Rom cubic: passes through the voxels, may overshoot
};

/// The optical model a ray integrates (thesis ch. 3; docs/effects.md).
enum class Optics {
    emission_absorption,  ///< eq. 3.6: colour emitted and absorbed along the ray (the default)
    absorption,           ///< eq. 3.2: background * exp(-integral of extinction); the TF's colour is unused
    emission,             ///< eq. 3.4: background + integral of colour * extinction; nothing is attenuated
    maximum_intensity,    ///< the largest scalar on the ray, classified once (MIP)
};

/// Eq. 3.7: each sample's emission is attenuated by the transmittance towards the light, read from a light
/// volume swept once per light direction and transfer function (docs/effects.md).
struct Shadows {
    enum class Quality { high, medium, low };
    Quality quality = Quality::high;
    /// Voxels per light-volume cell along each axis: 1 (high), 2 (medium), 4 (low).
    int stride() const { return quality == Quality::high ? 1 : quality == Quality::medium ? 2 : 4; }
};

std::optional<Optics> parse_optics(std::string_view name);
std::string_view to_string(Optics optics);
std::string_view to_string(Shadows::Quality quality);

std::optional<Classification> parse_classification(std::string_view name);
std::optional<Filter> parse_filter(std::string_view name);

std::string_view to_string(Classification classification);
std::string_view to_string(Filter filter);

/// Blinn-Phong with a white light: colour * (ambient + diffuse * max(N.L, 0)) + specular * max(N.H, 0)^shininess,
/// N the unit negated gradient turned towards the viewer (two-sided); a zero gradient gives ambient + diffuse.
struct PhongShading {
    double ambient = 0.2;
    double diffuse = 0.7;
    double specular = 0.3;
    double shininess = 20.0;
    bool headlight = true;                  ///< light from the camera, along the view direction
    glm::dvec3 light_direction{0, 0, 1};    ///< when !headlight: unit vector from the scene towards the light (world)

    /// The same shading with the light direction turned into a volume's frame (Volume::to_frame_direction), where
    /// the renderers shade: a gradient g in the frame is D g in the world, and dot(D g, l) = dot(g, D^T l).
    PhongShading in_frame_of(const Volume& volume) const {
        PhongShading turned = *this;
        turned.light_direction = volume.to_frame_direction(light_direction);
        return turned;
    }
};

struct Sampling {
    double step = 0.5;                ///< in units of the smallest voxel spacing
    double early_termination = 0.99;  ///< stop a ray once its opacity reaches this; 1 switches it off
    bool empty_space_skipping = true; ///< skip macrocells the transfer function makes transparent (image unchanged)
    bool jitter = false;              ///< offset each ray's sample lattice by a deterministic per-pixel fraction
};

/// Options of the OpenGL renderers ("gl" in the scene).
struct GlOptions {
    enum class Framebuffer { rgba8, rgba16f, rgba32f };
    /// Precision of the render target the blending accumulates into. Float by default: 8 and 16 bits lose faint
    /// slices entirely (docs/gl-backend.md).
    Framebuffer framebuffer = Framebuffer::rgba32f;
    bool interpolate_slices = false;                 ///< gl2d: blend adjacent slices into intermediate ones
};

std::string_view to_string(GlOptions::Framebuffer framebuffer);

struct Preintegration {
    std::size_t resolution = 256;  ///< the table is resolution x resolution over the data range
};

struct ImageSettings {
    int width = 512;
    int height = 512;
    glm::dvec3 background{0.0};
};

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
    std::shared_ptr<const Volume> volume;  ///< null until load_scene_volume()
    TransferFunction1D transfer_function;  ///< "type": "1d"
    /// "type": "isovalue_contours", "region_boundaries" or "2d"; when set it classifies instead of transfer_function.
    std::optional<TransferFunction2D> transfer_function_2d;
    Classification classification = Classification::post;
    Optics optics = Optics::emission_absorption;
    std::optional<Shadows> shadows;  ///< nullopt: no shadows (the default)
    std::optional<PhongShading> shading;  ///< nullopt: "shading": "none"
    GradientOperator gradient = GradientOperator::central;
    Filter filter = Filter::trilinear;
    Sampling sampling;
    /// "sampling": {"max_error": ...}, an error budget instead of a step: the render plan chooses the step (and post
    /// or pre-integration) that the calibrated model expects to keep the image's RMSE within it
    /// (include/volren/core/sampling_budget.h). When set, `sampling.step` was not given and the plan's step replaces it.
    std::optional<double> sampling_max_error;
    Preintegration preintegration;
    GlOptions gl;
    CameraSetting camera = OrbitView{};
    ImageSettings image;
    std::string renderer = "cpu";  ///< "cpu", "gl2d", "gl3d" or "glray"
};

/// Parses scene JSON. Relative paths resolve against scene_path's directory. Each override is
/// "key.path=value" (value as JSON, or a bare string) applied before validation, as `volren render --set` does.
/// Unknown keys, wrong types and out-of-range values throw volren::Error naming the file and the key.
/// The volume is not loaded.
Scene parse_scene(std::string_view json_text, const std::filesystem::path& scene_path,
                  std::span<const std::string> overrides = {});

/// Reads and parses a scene file, then loads its volume.
Scene load_scene(const std::filesystem::path& scene_path, std::span<const std::string> overrides = {},
                 const LoadOptions& load_options = {});

/// Loads (or generates) the volume a scene names.
Volume load_scene_volume(const VolumeSource& source, const LoadOptions& load_options = {});

/// The scene's camera as an explicit camera (the orbit form fitted to the loaded volume's bounds).
/// Requires scene.volume for the orbit form.
Camera resolve_camera(const Scene& scene);

} // namespace volren
