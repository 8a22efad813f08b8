#pragma once
// The settings of a render that every renderer reads: the classification pipeline, the reconstruction filter, the
// optical model, shadows, sampling, pre-integration, the GL options and the image (docs/scene-format.md).

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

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
    // VTK's other blend modes (vtkVolumeMapper::SetBlendMode), docs/scene-format.md section 19:
    minimum_intensity,  ///< the smallest scalar on the ray, classified once (MINIMUM_INTENSITY_BLEND)
    average_intensity,  ///< the mean scalar along the ray (within "average_intensity.range"), classified once
    additive,           ///< the integral of normalised value x unit-distance opacity along the ray (ADDITIVE_BLEND)
    isosurface,         ///< the first crossing of each "isosurface.values" entry, found between samples, shaded
};

/// The optical models that read the transfer function at one opacity unit distance rather than per step: the blend
/// modes that classify one value per ray (maximum, minimum, average), sum a density (additive) or draw surfaces
/// (isosurface).
bool reads_unit_distance_opacity(Optics optics);
/// The blend modes that classify one scalar per ray (maximum, minimum and average intensity).
bool classifies_once_per_ray(Optics optics);

/// "isosurface": {"values": [...]}: with optics isosurface, the values whose first crossing along each ray is drawn,
/// each with the transfer function's colour and (unit-distance) opacity at its value.
struct Isosurfaces {
    std::vector<double> values;
};

/// "average_intensity": {"range": [low, high]}: with optics average_intensity, only the parts of a ray whose values
/// lie in [low, high] are averaged (VTK's AverageIPScalarRange); absent, every value is.
struct AverageIntensityRange {
    double low = 0.0;
    double high = 0.0;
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

struct Sampling {
    double step = 0.5;                 ///< in units of the smallest voxel spacing
    double early_termination = 0.99;   ///< stop a ray once its opacity reaches this; 1 switches it off
    bool empty_space_skipping = true;  ///< skip macrocells the transfer function makes transparent (image unchanged)
    bool jitter = false;               ///< offset each ray's sample lattice by a deterministic per-pixel fraction
};

/// Options of the OpenGL renderers ("gl" in the scene).
struct GlOptions {
    enum class Framebuffer { rgba8, rgba16f, rgba32f };
    /// Precision of the render target the blending accumulates into. Float by default: 8 and 16 bits lose faint
    /// slices entirely (docs/gl-backend.md).
    Framebuffer framebuffer = Framebuffer::rgba32f;
    bool interpolate_slices = false;  ///< gl2d: blend adjacent slices into intermediate ones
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

}  // namespace volren
