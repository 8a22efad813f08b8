#include <volren/cpu/raycaster.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

#include <glm/geometric.hpp>

#include <volren/core/classification_table.h>
#include <volren/core/error.h>
#include <volren/core/gradient.h>
#include <volren/core/preintegration_table.h>
#include <volren/core/stopwatch.h>
#include <volren/core/transfer_function_2d.h>

#include "light_volume.h"
#include "macrocells.h"
#include "parallel.h"
#include "preclassification.h"
#include "raycaster_data.h"
#include "sampling_pilot.h"
#include "reconstruction.h"
#include "shading.h"

namespace volren {

using namespace cpu;

namespace {

constexpr int tile_size = 32;

/// A classified sample: associated (opacity-weighted) colour and the opacity for one full step. The colour is
/// RGB, or one float where every colour is grey (the render plan's one composited channel).
template <class Colour>
struct BasicSample {
    Colour colour;
    float alpha;
};
using Sample = BasicSample<glm::vec3>;

/// Accumulates samples along a ray by the scene's optical model, a template parameter so that the inner loops
/// carry no choice. Each gives the ray's (colour, opacity): the pixel is colour + (1 - opacity) * background.
template <Optics model, class Colour>
struct Accumulator;

/// Emission-absorption front to back (thesis eq. 3.6 discretised, eq. 3.10-3.11; Porter & Duff 1984 "over"):
/// C += (1 - A) * c_assoc, A += (1 - A) * alpha.
template <class Colour>
struct Accumulator<Optics::emission_absorption, Colour> {
    Colour colour{0.0f};
    float opacity = 0.0f;
    void add(const Colour& associated_colour, float alpha) {
        const float transparency = 1.0f - opacity;
        colour += transparency * associated_colour;
        opacity += transparency * alpha;
    }
    glm::vec4 rgba() const { return glm::vec4(glm::vec3(colour), opacity); }
};

/// Absorption only (thesis eq. 3.2): the transmittance is the product of the samples' (1 - alpha), i.e.
/// exp(-integral of extinction); colour plays no part, the pixel is background * transmittance.
template <class Colour>
struct Accumulator<Optics::absorption, Colour> {
    float opacity = 0.0f;
    void add(const Colour&, float alpha) { opacity += (1.0f - opacity) * alpha; }
    glm::vec4 rgba() const { return glm::vec4(0.0f, 0.0f, 0.0f, opacity); }
};

/// Emission only (thesis eq. 3.4): the integral of colour * extinction, nothing attenuated. A sample of opacity
/// alpha over its segment has optical depth -ln(1 - alpha) (the extinction integral), so it adds
/// colour * depth; alpha is kept below 1 so that the depth of an opaque sample stays finite (at most 16.6).
/// Opacity stays 0: the background shows through unattenuated.
template <class Colour>
struct Accumulator<Optics::emission, Colour> {
    static constexpr float max_alpha = 1.0f - 1.0f / 16777216.0f;
    Colour colour{0.0f};
    float opacity = 0.0f;  ///< stays 0: nothing is attenuated, so early termination never fires
    void add(const Colour& associated_colour, float alpha) {
        if (!(alpha > 0.0f)) return;  // a transparent (or zero-length) segment emits nothing, and depth / alpha is 0/0
        const float depth = -std::log1p(-std::min(alpha, max_alpha));
        colour += associated_colour * (depth / alpha);
    }
    glm::vec4 rgba() const { return glm::vec4(glm::vec3(colour), 0.0f); }
};

/// A segment shorter than the step: its opacity is 1 - (1 - alpha_step)^fraction (exact for a homogeneous
/// segment) and its associated colour scales with the opacity. A segment of length 0 contributes nothing, whatever
/// its opacity: for alpha_step = 1 the product log1p(-1) * 0 would be -inf * 0 = NaN, so it is decided first.
template <class Colour>
BasicSample<Colour> shorten(const BasicSample<Colour>& full, float fraction) {
    if (!(fraction > 0.0f) || !(full.alpha > 0.0f)) return {Colour(0.0f), 0.0f};
    if (full.alpha >= 1.0f) return full;  // opaque over any positive length
    const float alpha = -std::expm1(std::log1p(-full.alpha) * fraction);
    return {full.colour * (alpha / full.alpha), alpha};
}

struct RayOutcome {
    glm::vec4 rgba{0.0f};
    std::uint64_t samples = 0;
    std::uint64_t skipped = 0;
    bool entered = false;
    bool terminated = false;
};

/// The lattice of one ray: samples at t_first + n*step (n < count), plus a leading sample at t_enter for the part
/// of the chord before t_first when the lattice is jittered. Segment lengths add up to the chord exactly.
struct RayLattice {
    Ray index_ray;  ///< index space; t measures world distance
    double t_enter = 0.0;
    double t_first = 0.0;
    double lead_length = 0.0;  ///< world length before t_first (0 without jitter)
    int count = 0;
    float last_fraction = 1.0f;         ///< length of the last lattice segment over the step
    glm::vec3 start{0.0f};              ///< index-space position of t_first
    glm::vec3 delta{0.0f};              ///< index-space step
    glm::dvec3 inverse_direction{0.0};  ///< 1 / index_ray.direction (inf where a component is 0)
};

std::optional<RayLattice> make_lattice(const CpuRaycasterData& data, const Ray& world_ray, float jitter) {
    RayLattice lattice;
    lattice.index_ray = Ray{(world_ray.origin - data.origin) / data.spacing, world_ray.direction / data.spacing};
    const auto interval = intersect_box(lattice.index_ray, glm::dvec3(0.0), glm::dvec3(data.grid.dims - 1));
    if (!interval) return std::nullopt;
    const double chord = interval->t_exit - interval->t_enter;
    if (!(chord > 0.0)) return std::nullopt;
    const double step = data.step_world;
    lattice.t_enter = interval->t_enter;
    lattice.lead_length = std::min(static_cast<double>(jitter) * step, chord);
    lattice.t_first = lattice.t_enter + lattice.lead_length;
    const double remaining = chord - lattice.lead_length;
    // The constructor bounds chord / step by max_samples_per_ray, so the count fits an int.
    lattice.count = remaining > 0.0 ? static_cast<int>(std::max(1.0, std::ceil(remaining / step))) : 0;
    double last_length = remaining - static_cast<double>(lattice.count - 1) * step;
    // Where the chord is (within rounding) a whole number of steps, the quotient can round up past it and leave a
    // last segment of length 0 or a few ulps (or even below 0): no such segment is marched, its sliver of length
    // goes to the segment before it (a relative change below 1e-9 of that segment).
    if (lattice.count > 1 && last_length <= 1e-9 * step) {
        --lattice.count;
        last_length += step;
    }
    lattice.last_fraction = static_cast<float>(std::clamp(last_length / step, 0.0, 1.0));
    lattice.start = glm::vec3(lattice.index_ray.origin + lattice.index_ray.direction * lattice.t_first);
    lattice.delta = glm::vec3(lattice.index_ray.direction * step);
    for (int axis = 0; axis < 3; ++axis) {
        const double d = lattice.index_ray.direction[axis];
        lattice.inverse_direction[axis] = d != 0.0 ? 1.0 / d : std::numeric_limits<double>::infinity();
    }
    return lattice;
}

/// Where the ray leaves the block of `radius` macrocells around `cell` (the cell alone for radius 1), as a lattice
/// coordinate: samples n < result lie inside the block (in exact arithmetic).
inline double block_exit(const CpuRaycasterData& data, const RayLattice& lattice, const glm::ivec3& cell, int radius) {
    const double t_exit = data.macrocells.exit_t(cell, radius, lattice.index_ray.origin, lattice.inverse_direction);
    return (t_exit - lattice.t_first) / data.step_world;
}

/// Empty-space skipping along one ray, looking a macrocell up once per cell the ray crosses rather than once per
/// sample: after a sample in a non-empty cell, the samples before the ray leaves that cell are taken unchecked.
/// (Were rounding to put the last of them just across the face in an empty cell, it would still classify as
/// transparent: an empty cell's recorded range covers every reconstruction within a voxel of it. The image is the
/// same as with a look-up per sample.)
class CellWalk {
public:
    CellWalk(const CpuRaycasterData& data, const RayLattice& lattice)
        : data_(data), lattice_(lattice), skipping_(!data.macrocells.empty()) {}
    /// The lattice index from which to go on after sample n at p: n itself when n is to be taken, else the first
    /// sample past the empty block holding p (at most lattice.count).
    [[gnu::always_inline]] int next_sample(int n, const glm::vec3& p) {
        return !skipping_ || n < checked_until_ ? n : enter_cell(n, p);
    }

private:
    [[gnu::noinline]] int enter_cell(int n, const glm::vec3& p) {
        const glm::ivec3 cell = data_.macrocells.cell_of(p);
        const int radius = data_.macrocells.empty_radius(cell);
        if (radius == 0) {
            checked_until_ = std::max(n + 1, static_cast<int>(std::ceil(block_exit(data_, lattice_, cell, 1))));
            return n;
        }
        // Skipped samples must lie in the empty block with a step of margin: those in [n, last_inside] do.
        const double last_inside = std::ceil(block_exit(data_, lattice_, cell, radius)) - 2.0;
        const int next = last_inside >= n ? static_cast<int>(last_inside) + 1 : n + 1;
        return std::min(next, lattice_.count);
    }

    const CpuRaycasterData& data_;
    const RayLattice& lattice_;
    bool skipping_;
    int checked_until_ = 0;  ///< samples before it lie in a cell already found not empty
};

// Marches one ray with a point-sampling classifier (pre, pre_grey, post): classify(p, sample) returns false for a
// transparent sample. Sample n stands for the segment up to sample n+1; the last for what is left of the chord.
template <Optics model, class Classifier>
RayOutcome march_points(const CpuRaycasterData& data, const Classifier& classify, const Ray& world_ray, float jitter) {
    RayOutcome outcome;
    const auto lattice_or_miss = make_lattice(data, world_ray, jitter);
    if (!lattice_or_miss) return outcome;
    const RayLattice& lattice = *lattice_or_miss;
    outcome.entered = true;
    using Colour = typename Classifier::Colour;
    Accumulator<model, Colour> accumulator;
    const float termination = data.early_termination;
    CellWalk cells(data, lattice);
    BasicSample<Colour> sample;

    if (lattice.lead_length > 0.0) {
        ++outcome.samples;
        const glm::vec3 p(lattice.index_ray.origin + lattice.index_ray.direction * lattice.t_enter);
        if (classify(p, sample)) {
            sample = shorten(sample, static_cast<float>(lattice.lead_length / data.step_world));
            accumulator.add(sample.colour, sample.alpha);
        }
    }
    for (int n = 0; n < lattice.count; ++n) {
        if (accumulator.opacity >= termination) {
            outcome.terminated = true;  // samples n.. are not taken
            break;
        }
        const glm::vec3 p = lattice.start + lattice.delta * static_cast<float>(n);
        if (const int next = cells.next_sample(n, p); next != n) {
            outcome.skipped += static_cast<std::uint64_t>(next - n);
            n = next - 1;
            continue;
        }
        ++outcome.samples;
        if (!classify(p, sample)) continue;
        if (n + 1 == lattice.count && lattice.last_fraction < 1.0f) sample = shorten(sample, lattice.last_fraction);
        accumulator.add(sample.colour, sample.alpha);
    }
    outcome.rgba = accumulator.rgba();
    return outcome;
}

// Maximum intensity projection: the largest reconstructed scalar on the ray, classified once with the transfer
// function's own (unit-distance) opacity. Every lattice sample is read: neither early termination nor empty-space
// skipping applies (a transparent cell may still hold the maximum).
template <class Voxel, FilterKind filter>
RayOutcome march_maximum(const CpuRaycasterData& data, const Voxel* voxels, const Ray& world_ray, float jitter) {
    RayOutcome outcome;
    const auto lattice_or_miss = make_lattice(data, world_ray, jitter);
    if (!lattice_or_miss) return outcome;
    const RayLattice& lattice = *lattice_or_miss;
    outcome.entered = true;
    float maximum = -std::numeric_limits<float>::infinity();
    auto visit = [&](const glm::vec3& p) {
        ++outcome.samples;
        const float value = reconstruct<float, filter>(voxels, data.grid, locate<filter>(data.grid, p, data.cubic));
        // A non-finite reconstruction (NaN or Inf voxels) is no sample; std::max would let NaN through.
        if (std::isfinite(value) && value > maximum) maximum = value;
    };
    if (lattice.lead_length > 0.0)
        visit(glm::vec3(lattice.index_ray.origin + lattice.index_ray.direction * lattice.t_enter));
    for (int n = 0; n < lattice.count; ++n)
        visit(lattice.start + lattice.delta * static_cast<float>(n));
    if (maximum > -std::numeric_limits<float>::infinity()) {
        const glm::vec4& entry = data.table_1d->lookup(maximum);
        outcome.rgba = glm::vec4(glm::vec3(entry) * entry.a, entry.a);
    }
    return outcome;
}

// Post-classification: reconstruct the scalar (and gradient), look the table up, shade.
// grey: every colour of the (1D) transfer function is grey, so one channel is classified, shaded and composited.
template <class Voxel, FilterKind filter, bool shaded, bool two_dimensional, bool shadowed, bool grey>
struct PostClassifier {
    using Colour = std::conditional_t<grey, float, glm::vec3>;
    const CpuRaycasterData& data;
    const Voxel* voxels;
    ShadingTerms terms;
    const LightVolume* light;  ///< shadowed: the transmittance towards the light (eq. 3.7)

    [[gnu::always_inline]] bool operator()(const glm::vec3& p, BasicSample<Colour>& sample) const {
        const auto footprint = locate<filter>(data.grid, p, data.cubic);
        const float value = reconstruct<float, filter>(voxels, data.grid, footprint);
        // A reconstruction touching a NaN or Inf voxel is not finite: such a sample is transparent.
        if constexpr (std::is_floating_point_v<Voxel>)
            if (!std::isfinite(value)) return false;
        glm::vec4 entry;
        glm::vec3 gradient(0.0f);
        if constexpr (two_dimensional) {
            gradient = reconstruct<glm::vec3, filter>(data.gradients().data(), data.grid, footprint);
            entry = data.table_2d->lookup(value, glm::length(gradient));
        } else {
            entry = data.table_1d->lookup(value);
        }
        if (entry.a <= 0.0f) return false;
        Colour colour;
        if constexpr (grey) colour = entry.r;
        else colour = glm::vec3(entry);
        float light_transmittance = 1.0f;
        if constexpr (shadowed) light_transmittance = light->transmittance(p);
        if constexpr (shaded) {
            if constexpr (!two_dimensional)
                gradient = reconstruct<glm::vec3, filter>(data.gradients().data(), data.grid, footprint);
            colour = shade(colour, gradient, terms, light_transmittance);
        } else if constexpr (shadowed) {
            colour *= light_transmittance;
        }
        sample = {colour * entry.a, entry.a};
        return true;
    }
};

// Pre-classification (Levoy 1988 with Wittenbrink et al. 1998): interpolate associated colour and opacity, then
// correct the opacity for the step; the associated colour scales by the same factor.
template <FilterKind filter, bool grey>
struct PreClassifier {
    using Colour = std::conditional_t<grey, float, glm::vec3>;  ///< pre_grey composites its one channel
    const CpuRaycasterData& data;
    const PreclassifiedVolume& volume;

    [[gnu::always_inline]] bool operator()(const glm::vec3& p, BasicSample<Colour>& sample) const {
        const auto footprint = locate<filter>(data.grid, p, data.cubic);
        Colour colour;
        float alpha;
        if constexpr (grey) {
            const glm::vec2 v = reconstruct<glm::vec2, filter>(volume.grey.data(), data.grid, footprint);
            colour = v.x;
            alpha = v.y;
        } else {
            const glm::vec4 v = reconstruct<glm::vec4, filter>(volume.rgba.data(), data.grid, footprint);
            colour = glm::vec3(v);
            alpha = v.a;
        }
        // Catmull-Rom's negative lobes can overshoot: keep opacity in [0,1] and colour within it.
        alpha = std::min(alpha, 1.0f);
        if (!(alpha > 0.0f)) return false;
        colour = glm::clamp(colour, Colour(0.0f), Colour(alpha));
        const float corrected = data.opacity_ratio.corrected(alpha);
        sample = {colour * (corrected / alpha), corrected};
        return true;
    }
};

// Pre-integrated classification (Engel, Kraus & Ertl 2001): per segment, the integral for the scalar at its
// front and back (PreintegrationTable::segment: exact opacity from the extinction's antiderivative). Shading uses
// the mean of the gradients at both ends (see docs/pipelines.md).
template <Optics model, class Voxel, FilterKind filter, bool shaded, bool shadowed>
RayOutcome march_segments(const CpuRaycasterData& data, const Voxel* voxels, const ShadingTerms& terms,
                          const LightVolume* light, const Ray& world_ray, float jitter) {
    RayOutcome outcome;
    const auto lattice_or_miss = make_lattice(data, world_ray, jitter);
    if (!lattice_or_miss) return outcome;
    const RayLattice& lattice = *lattice_or_miss;
    outcome.entered = true;
    const PreintegrationTable& table = *data.preintegration;
    const float termination = data.early_termination;
    CellWalk cells(data, lattice);

    struct End {
        float value;
        glm::vec3 gradient;
        float light_transmittance;
    };
    auto read = [&](const glm::vec3& p) {
        const auto footprint = locate<filter>(data.grid, p, data.cubic);
        End end{reconstruct<float, filter>(voxels, data.grid, footprint), glm::vec3(0.0f), 1.0f};
        if constexpr (shaded)
            end.gradient = reconstruct<glm::vec3, filter>(data.gradients().data(), data.grid, footprint);
        if constexpr (shadowed) end.light_transmittance = light->transmittance(p);
        return end;
    };
    Accumulator<model, glm::vec3> accumulator;
    auto composite = [&](const End& front, const End& back, float fraction) {
        ++outcome.samples;
        if constexpr (std::is_floating_point_v<Voxel>)
            if (!std::isfinite(front.value) || !std::isfinite(back.value)) return;
        // The segment's exact opacity for its own length (a partial one included) and its mean colour, without
        // quantising its ends to the table's entries (PreintegrationTable::segment).
        const glm::vec4 entry = table.segment(front.value, back.value, fraction);
        if (!(entry.a > 0.0f)) return;
        Sample sample{glm::vec3(entry), entry.a};
        // The segment's light transmittance: the mean of both ends (like its gradient).
        [[maybe_unused]] const float light_transmittance =
            0.5f * (front.light_transmittance + back.light_transmittance);
        if constexpr (shaded) {
            Lighting lighting = volren::cpu::light(0.5f * (front.gradient + back.gradient), terms);
            if constexpr (shadowed) lighting = in_shadow(lighting, terms, light_transmittance);
            sample.colour = glm::min(sample.colour * lighting.colour_scale + lighting.specular * sample.alpha,
                                     glm::vec3(sample.alpha));
        } else if constexpr (shadowed) {
            sample.colour *= light_transmittance;
        }
        accumulator.add(sample.colour, sample.alpha);
    };

    const glm::vec3 entry_point(lattice.index_ray.origin + lattice.index_ray.direction * lattice.t_enter);
    End front = read(entry_point);
    if (lattice.lead_length > 0.0) {
        const End back = read(lattice.start);
        composite(front, back, static_cast<float>(lattice.lead_length / data.step_world));
        front = back;
    }
    // Segment n runs from lattice point n to point n + 1; the last one ends at the exit.
    const glm::vec3 exit_point(lattice.index_ray.origin +
                               lattice.index_ray.direction *
                                   (lattice.t_first + (lattice.count - 1 + lattice.last_fraction) * data.step_world));
    for (int n = 0; n < lattice.count; ++n) {
        if (accumulator.opacity >= termination) {
            outcome.terminated = true;
            break;
        }
        if (const int past = cells.next_sample(n, lattice.start + lattice.delta * static_cast<float>(n)); past != n) {
            // Segments with both ends inside an empty cell contribute exactly nothing.
            const int next = past - 1;
            if (next > n) {
                outcome.skipped += static_cast<std::uint64_t>(next - n);
                front = read(lattice.start + lattice.delta * static_cast<float>(next));
                n = next - 1;
                continue;
            }
        }
        const bool last = n + 1 == lattice.count;
        const End back = read(last ? exit_point : lattice.start + lattice.delta * static_cast<float>(n + 1));
        composite(front, back, last ? lattice.last_fraction : 1.0f);
        front = back;
    }
    outcome.rgba = accumulator.rgba();
    return outcome;
}

// A stratified offset of each ray's lattice in [0,1), fixed per pixel (a hash, not a random generator) so that
// frames are reproducible and thread counts do not matter.
inline float pixel_jitter(int x, int y) {
    std::uint32_t h = static_cast<std::uint32_t>(x) * 0x8da6b343u ^ static_cast<std::uint32_t>(y) * 0xd8163841u;
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

struct FrameCounters {
    std::atomic<std::uint64_t> rays{0}, samples{0}, skipped{0}, terminated{0};
};

template <class MarchRay>
void render_tiles(const CameraRays& rays, const ImageSettings& settings, const RenderOptions& options, bool jitter,
                  const MarchRay& march_ray, Image& image, FrameCounters& counters) {
    const glm::vec3 background(settings.background);
    const int tiles_x = (settings.width + tile_size - 1) / tile_size;
    const int tiles_y = (settings.height + tile_size - 1) / tile_size;
    const int tile_count = tiles_x * tiles_y;
    std::atomic<int> tiles_done{0};
    detail::parallel_for(0, tile_count, 1, [&](int first_tile, int end_tile) {
        for (int tile = first_tile; tile != end_tile; ++tile) {
            if (options.cancel && options.cancel->load(std::memory_order_relaxed)) return;  // frame abandoned
            const int x0 = (tile % tiles_x) * tile_size, y0 = (tile / tiles_x) * tile_size;
            const int x1 = std::min(x0 + tile_size, settings.width), y1 = std::min(y0 + tile_size, settings.height);
            std::uint64_t tile_rays = 0, tile_samples = 0, tile_skipped = 0, tile_terminated = 0;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    const RayOutcome outcome = march_ray(rays.pixel_ray(x, y), jitter ? pixel_jitter(x, y) : 0.0f);
                    tile_rays += outcome.entered;
                    tile_samples += outcome.samples;
                    tile_skipped += outcome.skipped;
                    tile_terminated += outcome.terminated;
                    const float transparency = 1.0f - outcome.rgba.a;
                    image.at(x, y) = glm::vec4(glm::vec3(outcome.rgba) + transparency * background, outcome.rgba.a);
                }
            counters.rays += tile_rays;
            counters.samples += tile_samples;
            counters.skipped += tile_skipped;
            counters.terminated += tile_terminated;
            const int done = ++tiles_done;
            if (options.progress) options.progress(static_cast<double>(done) / tile_count);
        }
    });
}

/// Calls f with std::true_type or std::false_type: a runtime choice made once, a constant in the kernel.
template <class F>
void with_constant(bool value, const F& f) {
    if (value) f(std::true_type{});
    else f(std::false_type{});
}

// The frame's kernel, chosen once per frame by optical model, pipeline, voxel type, filter, shading and shadows:
// the inner loops see only compile-time constants.
struct Frame {
    const CpuRaycasterData& data;
    const CameraRays& rays;
    const ImageSettings& settings;
    const RenderOptions& options;
    const ShadingTerms& terms;
    const PreclassifiedVolume* preclassified;
    const LightVolume* light;  ///< null without shadows (or, pre-classified, baked into the voxels already)
    Image& image;
    FrameCounters& counters;

    template <class MarchRay>
    void tiles(const MarchRay& march_ray) const {
        render_tiles(rays, settings, options, data.jitter, march_ray, image, counters);
    }

    template <Optics model, class Classifier>
    void points(const Classifier& classifier) const {
        tiles([&](const Ray& ray, float jitter) { return march_points<model>(data, classifier, ray, jitter); });
    }

    template <Optics model, class Voxel, FilterKind filter, bool shaded, bool shadowed>
    void with_lighting(const Voxel* voxels) const {
        if (data.classification == Classification::preintegrated) {
            // The table integrates emission with absorption: emission-only scenes are rejected when parsed.
            if constexpr (model != Optics::emission)
                tiles([&](const Ray& ray, float jitter) {
                    return march_segments<model, Voxel, filter, shaded, shadowed>(data, voxels, terms, light, ray,
                                                                                  jitter);
                });
            return;
        }
        if (data.table_2d) {
            points<model>(PostClassifier<Voxel, filter, shaded, true, shadowed, false>{data, voxels, terms, light});
            return;
        }
        with_constant(data.plan.colour_channels == 1, [&](auto grey) {
            points<model>(PostClassifier<Voxel, filter, shaded, false, shadowed, decltype(grey)::value>{data, voxels,
                                                                                                        terms, light});
        });
    }

    template <Optics model, class Voxel, FilterKind filter>
    void with_model(const Voxel* voxels) const {
        if (data.classification == Classification::pre)
            return points<model>(PreClassifier<filter, false>{data, *preclassified});
        if (data.classification == Classification::pre_grey)
            return points<model>(PreClassifier<filter, true>{data, *preclassified});
        if constexpr (model == Optics::absorption) {
            with_lighting<model, Voxel, filter, false, false>(voxels);  // no emission: nothing to light or shadow
        } else {
            with_constant(data.shading.has_value(), [&](auto shaded) {
                with_constant(light != nullptr, [&](auto shadowed) {
                    with_lighting<model, Voxel, filter, decltype(shaded)::value, decltype(shadowed)::value>(voxels);
                });
            });
        }
    }

    template <class Voxel, FilterKind filter>
    void with_filter(const Voxel* voxels) const {
        switch (data.optics) {
        case Optics::emission_absorption: with_model<Optics::emission_absorption, Voxel, filter>(voxels); break;
        case Optics::absorption: with_model<Optics::absorption, Voxel, filter>(voxels); break;
        case Optics::emission: with_model<Optics::emission, Voxel, filter>(voxels); break;
        case Optics::maximum_intensity:
            tiles(
                [&](const Ray& ray, float jitter) { return march_maximum<Voxel, filter>(data, voxels, ray, jitter); });
            break;
        }
    }

    template <class Voxel>
    void with_voxels(const Voxel* voxels) const {
        switch (data.filter_kind) {
        case FilterKind::nearest: with_filter<Voxel, FilterKind::nearest>(voxels); break;
        case FilterKind::trilinear: with_filter<Voxel, FilterKind::trilinear>(voxels); break;
        case FilterKind::cubic: with_filter<Voxel, FilterKind::cubic>(voxels); break;
        }
    }

    void run() const {
        if (data.volume->type() == ScalarType::uint8) with_voxels(data.volume->data<std::uint8_t>().data());
        else with_voxels(data.float_voxels());
    }
};

}  // namespace

CpuRaycaster::CpuRaycaster(const Scene& scene, const StageForcing& forcing)
    : data_(std::make_unique<CpuRaycasterData>(scene, forcing)) {
    // sampling.max_error: the model's step is refined by measuring it on this scene's view.
    cpu::refine_sampling_by_pilot(*this, *data_, scene);
}
CpuRaycaster::~CpuRaycaster() = default;

void CpuRaycaster::set_transfer_functions(const TransferFunction1D& function,
                                          const std::optional<TransferFunction2D>& function_2d) {
    require_same_transfer_function_kind(data_->scene.transfer_function_2d.has_value(), function_2d, RendererKind::cpu);
    if (data_->scene.sampling_max_error) {
        // The error budget's step and pilot depend on the transfer function: planned again from the start.
        Scene edited = data_->scene;
        edited.transfer_function = function;
        edited.transfer_function_2d = function_2d;
        data_ = std::make_unique<CpuRaycasterData>(edited, data_->forcing);  // throws before replacing anything
        cpu::refine_sampling_by_pilot(*this, *data_, edited);
        return;
    }
    // Checks the edit before it changes anything: a refusal leaves this renderer as it was.
    data_->set_transfer_functions(function, function_2d);
}

double CpuRaycaster::setup_seconds() const {
    return data_->setup_seconds;
}
const RenderPlan& CpuRaycaster::plan() const {
    return data_->plan;
}

Image CpuRaycaster::render(const Camera& camera, const ImageSettings& settings, const RenderOptions& options,
                           RenderStats* stats) const {
    // Every ray marches in the volume's frame (Volume::to_frame), where the volume is an axis-aligned box.
    const CameraRays rays = CameraRays(camera, settings.width, settings.height).in_frame_of(*data_->volume);
    Image image(settings.width, settings.height);
    FrameCounters counters;
    const int threads = options.threads > 0 ? options.threads : detail::max_concurrency();
    const auto start = Clock::now();
    ShadingTerms terms;
    if (data_->shading) terms = make_shading_terms(*data_->shading, rays.view_direction());
    double classify_seconds = 0.0;
    std::vector<StageMeasurement> frame_stages;
    detail::run_with_threads(threads, [&] {
        // A headlight's light volume moves with the camera: it is swept per frame, else it was built once.
        const LightVolume* light = data_->light_volume ? &*data_->light_volume : nullptr;
        std::optional<LightVolume> light_per_frame;
        if (data_->plan.light_volume_per_frame) {
            const auto light_start = Clock::now();
            light_per_frame = data_->build_light_volume(-rays.view_direction());
            light = &*light_per_frame;
            frame_stages.push_back({"light_volume", seconds_since(light_start), light->bytes(), true});
        }
        if (!data_->shadows) light = nullptr;  // a forced light volume is built, never read
        // Pre-classification that depends on the view (a headlight) runs per frame; otherwise it was done once.
        const PreclassifiedVolume* preclassified = data_->preclassified ? &*data_->preclassified : nullptr;
        std::optional<PreclassifiedVolume> per_frame;
        if (data_->needs_per_frame_preclassification()) {
            const auto classify_start = Clock::now();
            per_frame = preclassify(*data_, data_->shading ? &terms : nullptr, light);
            preclassified = &*per_frame;
            classify_seconds = seconds_since(classify_start);
            frame_stages.push_back(
                {"preclassification", classify_seconds,
                 per_frame->rgba.size() * sizeof(glm::vec4) + per_frame->grey.size() * sizeof(glm::vec2), true});
        }
        // Pre-classified voxels carry their shadows already.
        Frame{*data_, rays,    settings, options, terms, preclassified, data_->pre_classified() ? nullptr : light,
              image,  counters}
            .run();
    });
    if (stats) {
        stats->seconds = seconds_since(start);
        stats->setup_seconds = data_->setup_seconds;
        stats->setup = data_->setup_breakdown;
        stats->classify_seconds = classify_seconds;
        stats->rays = counters.rays;
        stats->samples = counters.samples;
        stats->samples_skipped = counters.skipped;
        stats->rays_terminated_early = counters.terminated;
        stats->threads = threads;
        stats->stages = data_->stages;
        stats->stages.insert(stats->stages.end(), frame_stages.begin(), frame_stages.end());
    }
    return image;
}

Image render_cpu(const Scene& scene, const RenderOptions& options, RenderStats* stats) {
    const CpuRaycaster raycaster(scene);
    return raycaster.render(resolve_camera(scene), scene.image, options, stats);
}

}  // namespace volren
