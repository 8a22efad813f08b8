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
#include "packet_march.h"
#include "ray_march.h"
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
        if (classify(lattice.lead_point(), sample)) {
            sample = shorten(sample, static_cast<float>(lattice.lead_length / data.step_world));
            accumulator.add(sample.colour, sample.alpha);
        }
    }
    for (int n = lattice.first; n < lattice.count; ++n) {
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

/// A value classified once per ray with the transfer function's own (unit-distance) opacity: the maximum, minimum
/// and average intensity's pixel.
/// The ray's lattice with outcome.entered set, or nullopt for a ray that misses the volume (or the cut).
inline std::optional<RayLattice> enter_lattice(const CpuRaycasterData& data, const Ray& world_ray, float jitter,
                                               RayOutcome& outcome) {
    auto lattice = make_lattice(data, world_ray, jitter);
    outcome.entered = lattice.has_value();
    return lattice;
}

inline glm::vec4 classified_once(const CpuRaycasterData& data, float value) {
    const glm::vec4& entry = data.table_1d->lookup(value);
    return glm::vec4(glm::vec3(entry) * entry.a, entry.a);
}

// Maximum intensity projection (largest) or VTK's MINIMUM_INTENSITY_BLEND: the largest or smallest reconstructed
// scalar on the ray, classified once with the transfer function's own (unit-distance) opacity. Every lattice sample
// is read: neither early termination nor empty-space skipping applies (a transparent cell may still hold the
// extremum).
template <class Sampler, FilterKind filter, bool largest>
RayOutcome march_extremum(const CpuRaycasterData& data, const Sampler& sampler, const Ray& world_ray, float jitter) {
    RayOutcome outcome;
    const auto lattice_or_miss = make_lattice(data, world_ray, jitter);
    if (!lattice_or_miss) return outcome;
    const RayLattice& lattice = *lattice_or_miss;
    outcome.entered = true;
    constexpr float none = largest ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
    float extremum = none;
    auto visit = [&](const glm::vec3& p) {
        ++outcome.samples;
        const float value = sampler.template value<filter>(sampler.template locate<filter>(p));
        // A non-finite reconstruction (NaN or Inf voxels) is no sample; std::max would let NaN through.
        if (std::isfinite(value) && (largest ? value > extremum : value < extremum)) extremum = value;
    };
    if (lattice.lead_length > 0.0) visit(lattice.lead_point());
    for (int n = lattice.first; n < lattice.count; ++n)
        visit(lattice.start + lattice.delta * static_cast<float>(n));
    if (extremum != none) outcome.rgba = classified_once(data, extremum);
    return outcome;
}

/// Where for_each_segment's first segment starts: the leading point, or lattice point `first` when there is no
/// leading segment. The kernels read their first front value here, at the same point.
inline glm::vec3 first_front(const RayLattice& lattice) {
    if (lattice.lead_length > 0.0 || lattice.first >= lattice.count) return lattice.lead_point();
    return lattice.start + lattice.delta * static_cast<float>(lattice.first);
}

/// Calls segment(front, back, t_front, length) for each segment of the ray's interval, front to back: the leading
/// one from t_lead to lattice point `first`, one per lattice step, and the last, up to the interval's end. Stops
/// when segment returns false.
template <class Segment>
void for_each_segment(const RayLattice& lattice, double step, const Segment& segment) {
    glm::vec3 front = first_front(lattice);
    double t = lattice.t_lead;
    if (lattice.lead_length > 0.0) {
        if (!segment(front, lattice.lead_end, t, lattice.lead_length)) return;
        front = lattice.lead_end;
        t += lattice.lead_length;
    }
    const glm::vec3 exit_point(lattice.index_ray.origin +
                               lattice.index_ray.direction *
                                   (lattice.t_first + (lattice.count - 1 + lattice.last_fraction) * step));
    for (int n = lattice.first; n < lattice.count; ++n) {
        const bool last = n + 1 == lattice.count;
        const glm::vec3 back = last ? exit_point : lattice.start + lattice.delta * static_cast<float>(n + 1);
        const double length = last ? lattice.last_fraction * step : step;
        if (!segment(front, back, t, length)) return;
        front = back;
        t += length;
    }
}

// Average intensity (VTK's AVERAGE_INTENSITY_BLEND): the mean scalar along the ray, each segment weighted by its
// length with the trapezoidal rule (exact for a scalar linear along the ray, as a linear ramp is under any of the
// filters but the cubic B-spline), over the segments whose both ends lie in average_intensity.range; classified
// once with the unit-distance table.
template <class Sampler, FilterKind filter>
RayOutcome march_average(const CpuRaycasterData& data, const Sampler& sampler, const Ray& world_ray, float jitter) {
    RayOutcome outcome;
    const auto lattice_or_miss = enter_lattice(data, world_ray, jitter, outcome);
    if (!lattice_or_miss) return outcome;
    auto value_at = [&](const glm::vec3& p) {
        return sampler.template value<filter>(sampler.template locate<filter>(p));
    };
    const auto range = data.scene.average_range;
    auto counted = [&](float v) { return std::isfinite(v) && (!range || (v >= range->low && v <= range->high)); };
    double weighted = 0.0, length_in_range = 0.0;
    float front_value = value_at(first_front(*lattice_or_miss));
    for_each_segment(*lattice_or_miss, data.step_world,
                     [&](const glm::vec3&, const glm::vec3& back, double, double length) {
                         const float back_value = value_at(back);
                         ++outcome.samples;
                         if (counted(front_value) && counted(back_value)) {
                             weighted += 0.5 * (double(front_value) + double(back_value)) * length;
                             length_in_range += length;
                         }
                         front_value = back_value;
                         return true;
                     });
    if (length_in_range > 0.0) outcome.rgba = classified_once(data, static_cast<float>(weighted / length_in_range));
    return outcome;
}

// Additive (VTK's ADDITIVE_BLEND): the integral along the ray of the value normalised to the data range times its
// unit-distance opacity, per opacity unit distance, by the trapezoidal rule per segment: a grey emission that
// nothing attenuates (the pixel is background + sum).
template <class Sampler, FilterKind filter>
RayOutcome march_additive(const CpuRaycasterData& data, const Sampler& sampler, const Ray& world_ray, float jitter) {
    RayOutcome outcome;
    const auto lattice_or_miss = enter_lattice(data, world_ray, jitter, outcome);
    if (!lattice_or_miss) return outcome;
    // The value normalised to the table's domain, the data range: (v - minimum) * scale / last (0 for one value).
    const TableIndex mapping = data.table_1d->index_mapping();
    const double low = mapping.minimum, inverse_width = mapping.last > 0.0f ? mapping.scale / mapping.last : 0.0;
    const double inverse_unit = 1.0 / data.scene.transfer_function.opacity_unit_distance;
    auto density = [&](const glm::vec3& p) {
        const float v = sampler.template value<filter>(sampler.template locate<filter>(p));
        if (!std::isfinite(v)) return 0.0;
        return std::clamp((double(v) - low) * inverse_width, 0.0, 1.0) * double(data.table_1d->lookup(v).a);
    };
    double sum = 0.0;
    double front = density(first_front(*lattice_or_miss));
    for_each_segment(*lattice_or_miss, data.step_world,
                     [&](const glm::vec3&, const glm::vec3& back_point, double, double length) {
                         const double back = density(back_point);
                         ++outcome.samples;
                         sum += 0.5 * (front + back) * length * inverse_unit;
                         front = back;
                         return true;
                     });
    outcome.rgba = glm::vec4(glm::vec3(static_cast<float>(sum)), 0.0f);
    return outcome;
}

/// Walks a ray's segments front to back, passing over empty space: the leading one (when the ray has one), then
/// one per lattice step, the last up to the interval's end. read(p) gives the data of a segment's end at p; front
/// is the first front's; segment(front, back, n, fraction) handles the segment from lattice point n (-1: the leading
/// one) over `fraction` of a step; proceed() is asked before each lattice segment. A segment with both ends in one
/// block of empty cells, or in adjacent ones (whose ranges overlap), is passed over and the end after it read
/// afresh: the pipelines that call this make such segments contribute exactly nothing (pre-integration: a
/// transparent range; isosurfaces: no value in the range, so both ends lie on one side of each).
template <class End, class Read, class Segment, class Proceed>
void walk_segments(const CpuRaycasterData& data, const RayLattice& lattice, End front, const Read& read,
                   const Segment& segment, const Proceed& proceed, RayOutcome& outcome) {
    if (lattice.lead_length > 0.0) {
        const End back = read(lattice.lead_end);
        segment(front, back, -1, static_cast<float>(lattice.lead_length / data.step_world));
        front = back;
    }
    const glm::vec3 exit_point(lattice.index_ray.origin +
                               lattice.index_ray.direction *
                                   (lattice.t_first + (lattice.count - 1 + lattice.last_fraction) * data.step_world));
    CellWalk cells(data, lattice);
    for (int n = lattice.first; n < lattice.count; ++n) {
        if (!proceed()) break;
        if (const int past = cells.next_sample<true>(n, lattice.start + lattice.delta * static_cast<float>(n));
            past != n) {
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
        segment(front, back, n, last ? lattice.last_fraction : 1.0f);
        front = back;
    }
}

// Isosurfaces (VTK's ISOSURFACE_BLEND): along the ray, the first crossing of each of isosurface.values, found
// between two samples whose values lie on either side of it by bisecting the reconstruction along the segment
// (40 halvings: 2^-40 of a step, far below 1e-3 voxel), then classified with the transfer function's colour and
// unit-distance opacity at that value, shaded with the gradient there, and composited front to back ("over").
// A value crossed twice within one segment (in and out again between two samples) is not seen: the step bounds
// the thinnest feature found, as for every sampled renderer.
template <class Sampler, FilterKind filter, bool shaded>
RayOutcome march_isosurfaces(const CpuRaycasterData& data, const Sampler& sampler, const ShadingTerms& terms,
                             const Ray& world_ray, float jitter) {
    RayOutcome outcome;
    const auto lattice_or_miss = enter_lattice(data, world_ray, jitter, outcome);
    if (!lattice_or_miss) return outcome;
    const RayLattice& lattice = *lattice_or_miss;
    const std::vector<double>& values = data.scene.isosurfaces.values;
    const std::uint32_t every_value = (1u << values.size()) - 1u;
    std::uint32_t found = 0;  // bit v: values[v] was crossed already (at most 16 values, scene_file.cpp)
    auto value_at = [&](const glm::vec3& p) {
        return sampler.template value<filter>(sampler.template locate<filter>(p));
    };
    Accumulator<Optics::emission_absorption, glm::vec3> accumulator;
    const float termination = data.early_termination;
    struct Hit {
        double s;
        std::size_t value;
    };
    Hit hits[16];
    struct End {
        glm::vec3 p;
        float value;
    };
    auto read = [&](const glm::vec3& p) { return End{p, value_at(p)}; };
    // The segment from lattice point n (-1: the leading one) over `fraction` of a step.
    auto segment = [&](const End& front, const End& back, int n, float fraction) {
        ++outcome.samples;
        const double t = n < 0 ? lattice.t_lead : lattice.t_first + n * data.step_world;
        const double length = n < 0 ? lattice.lead_length : fraction * data.step_world;
        int hit_count = 0;
        if (std::isfinite(front.value) && std::isfinite(back.value)) {
            for (std::size_t v = 0; v < values.size(); ++v) {
                if (found & (1u << v)) continue;
                const float iso = static_cast<float>(values[v]);
                const bool front_below = front.value <= iso;
                if (front_below == (back.value <= iso)) continue;
                // Bisection on s in [0, 1] along front + (back - front) s, keeping the crossing bracketed.
                double lo = 0.0, hi = 1.0;
                for (int halving = 0; halving < 40; ++halving) {
                    const double mid = 0.5 * (lo + hi);
                    const float at = value_at(front.p + (back.p - front.p) * static_cast<float>(mid));
                    if ((at <= iso) == front_below) lo = mid;
                    else hi = mid;
                }
                hits[hit_count++] = {0.5 * (lo + hi), v};
                found |= 1u << v;
            }
        }
        std::sort(hits, hits + hit_count, [](const Hit& a, const Hit& b) { return a.s < b.s; });
        for (int h = 0; h < hit_count; ++h) {
            if (!(outcome.depth < std::numeric_limits<float>::infinity()))
                outcome.depth = static_cast<float>(t + hits[h].s * length);
            const float iso = static_cast<float>(values[hits[h].value]);
            const glm::vec4& entry = data.table_1d->lookup(iso);
            if (!(entry.a > 0.0f)) continue;
            glm::vec3 colour(entry);
            if constexpr (shaded) {
                const glm::vec3 p = front.p + (back.p - front.p) * static_cast<float>(hits[h].s);
                colour =
                    shade(colour, sampler.template gradient<filter>(sampler.template locate<filter>(p)), terms, 1.0f);
            }
            accumulator.add(colour * entry.a, entry.a);
        }
    };
    // Segments passed over (walk_segments) have both ends on one side of every value: no crossing is lost, and
    // the image is the same with skipping on or off. Once every value is crossed nothing further can add to the
    // pixel: the march ends (exact, not a threshold: not counted as terminated early).
    walk_segments(
        data, lattice, read(first_front(lattice)), read, segment,
        [&] {
            if (found == every_value) return false;
            if (accumulator.opacity >= termination) {
                outcome.terminated = true;
                return false;
            }
            return true;
        },
        outcome);
    outcome.rgba = accumulator.rgba();
    return outcome;
}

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
template <Optics model, class Sampler, FilterKind filter, bool shaded, bool shadowed>
RayOutcome march_segments(const CpuRaycasterData& data, const Sampler& sampler, const ShadingTerms& terms,
                          const LightVolume* light, const Ray& world_ray, float jitter) {
    using Voxel = typename Sampler::voxel_type;
    RayOutcome outcome;
    const auto lattice_or_miss = make_lattice(data, world_ray, jitter);
    if (!lattice_or_miss) return outcome;
    const RayLattice& lattice = *lattice_or_miss;
    outcome.entered = true;
    const PreintegrationTable& table = *data.preintegration;
    const float termination = data.early_termination;

    struct End {
        float value;
        glm::vec3 gradient;
        float light_transmittance;
    };
    auto read = [&](const glm::vec3& p) {
        const auto footprint = sampler.template locate<filter>(p);
        End end{sampler.template value<filter>(footprint), glm::vec3(0.0f), 1.0f};
        if constexpr (shaded) end.gradient = sampler.template gradient<filter>(footprint);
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

    // Segments passed over (walk_segments) lie in cells the table makes transparent: they contribute nothing.
    walk_segments(
        data, lattice, read(lattice.lead_point()), read,
        [&](const End& front, const End& back, int, float fraction) { composite(front, back, fraction); },
        [&] {
            if (accumulator.opacity >= termination) {
                outcome.terminated = true;
                return false;
            }
            return true;
        },
        outcome);
    outcome.rgba = accumulator.rgba();
    return outcome;
}

struct FrameCounters {
    std::atomic<std::uint64_t> rays{0}, samples{0}, skipped{0}, terminated{0};
};

/// Runs march_tile(PixelRect, TileCounts&) over the image's tiles on the worker threads, with cancel and progress.
template <class MarchTile>
void render_tiles(const ImageSettings& settings, const RenderOptions& options, const MarchTile& march_tile,
                  FrameCounters& counters) {
    const int tiles_x = (settings.width + tile_size - 1) / tile_size;
    const int tiles_y = (settings.height + tile_size - 1) / tile_size;
    const int tile_count = tiles_x * tiles_y;
    std::atomic<int> tiles_done{0};
    detail::parallel_for(0, tile_count, 1, [&](int first_tile, int end_tile) {
        for (int tile = first_tile; tile != end_tile; ++tile) {
            if (options.cancel && options.cancel->load(std::memory_order_relaxed)) return;  // frame abandoned
            const int x0 = (tile % tiles_x) * tile_size, y0 = (tile / tiles_x) * tile_size;
            const PixelRect rect{x0, y0, std::min(x0 + tile_size, settings.width),
                                 std::min(y0 + tile_size, settings.height)};
            TileCounts tile_counts;
            march_tile(rect, tile_counts);
            counters.rays += tile_counts.rays;
            counters.samples += tile_counts.samples;
            counters.skipped += tile_counts.skipped;
            counters.terminated += tile_counts.terminated;
            const int done = ++tiles_done;
            if (options.progress) options.progress(static_cast<double>(done) / tile_count);
        }
    });
}

/// The scalar kernel's tile: one ray after another.
template <class MarchRay>
void march_tile_rays(const CameraRays& rays, const glm::vec3& background, bool jitter, const MarchRay& march_ray,
                     const PixelRect& rect, Image& image, std::vector<float>* depth, TileCounts& counts) {
    for (int y = rect.y0; y < rect.y1; ++y)
        for (int x = rect.x0; x < rect.x1; ++x) {
            const RayOutcome outcome = march_ray(rays.pixel_ray(x, y), jitter ? pixel_jitter(x, y) : 0.0f);
            counts.add(outcome);
            image.at(x, y) = pixel_colour(outcome.rgba, background);
            if (depth) (*depth)[static_cast<std::size_t>(y) * image.width() + x] = outcome.depth;
        }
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
    int bricks_per_tile = 1;  ///< a volume read in place: the bricks each tile may hold pinned (BrickSampler)

    /// make_march_ray() is called once per tile: the marcher it returns (with its copy of the classifier or
    /// sampler, whose brick pins are the tile's own) marches that tile's rays.
    template <class MakeMarchRay>
    void tiles(const MakeMarchRay& make_march_ray) const {
        const glm::vec3 background(settings.background);
        render_tiles(
            settings, options,
            [&](const PixelRect& rect, TileCounts& counts) {
                const auto march_ray = make_march_ray();
                march_tile_rays(rays, background, data.jitter, march_ray, rect, image, options.depth, counts);
            },
            counters);
    }

    template <Optics model, class Classifier>
    void points(const Classifier& classifier) const {
        tiles([&] {
            return [this, classifier](const Ray& ray, float jitter) {
                return march_points<model>(data, classifier, ray, jitter);
            };
        });
    }

    template <Optics model, class Sampler, FilterKind filter, bool shaded, bool shadowed>
    void with_lighting(const Sampler& sampler) const {
        if (data.classification == Classification::preintegrated) {
            // The table integrates emission with absorption: emission-only scenes are rejected when parsed.
            if constexpr (model != Optics::emission)
                tiles([&] {
                    return [this, sampler](const Ray& ray, float jitter) {
                        return march_segments<model, Sampler, filter, shaded, shadowed>(data, sampler, terms, light,
                                                                                        ray, jitter);
                    };
                });
            return;
        }
        // A bricked volume takes 1D transfer functions without gradient opacity only (renderer_capabilities.cpp).
        if (data.table_2d) {
            if constexpr (!Sampler::bricked)
                points<model>(PostClassifier<Sampler, filter, shaded, cpu::ByGradient::table_2d, shadowed, false>{
                    data, sampler, terms, light});
            return;
        }
        if (data.gradient_opacity) {
            if constexpr (!Sampler::bricked)
                points<model>(PostClassifier<Sampler, filter, shaded, cpu::ByGradient::opacity, shadowed, false>{
                    data, sampler, terms, light});
            return;
        }
        with_constant(data.plan.colour_channels == 1, [&](auto grey) {
            points<model>(
                PostClassifier<Sampler, filter, shaded, cpu::ByGradient::none, shadowed, decltype(grey)::value>{
                    data, sampler, terms, light});
        });
    }

    template <Optics model, class Sampler, FilterKind filter>
    void with_model(const Sampler& sampler) const {
        if constexpr (!Sampler::bricked) {  // pre-classification and shadows read whole-volume arrays
            if (data.classification == Classification::pre)
                return points<model>(PreClassifier<filter, false>{data, *preclassified});
            if (data.classification == Classification::pre_grey)
                return points<model>(PreClassifier<filter, true>{data, *preclassified});
        }
        if constexpr (model == Optics::absorption) {
            with_lighting<model, Sampler, filter, false, false>(sampler);  // no emission: nothing to light or shadow
        } else if constexpr (Sampler::bricked) {
            with_constant(data.shading.has_value(), [&](auto shaded) {
                with_lighting<model, Sampler, filter, decltype(shaded)::value, false>(sampler);
            });
        } else {
            with_constant(data.shading.has_value(), [&](auto shaded) {
                with_constant(light != nullptr, [&](auto shadowed) {
                    with_lighting<model, Sampler, filter, decltype(shaded)::value, decltype(shadowed)::value>(sampler);
                });
            });
        }
    }

    /// The blend modes that read the sampler alone: one kernel per ray (a call per ray, not per sample).
    template <class Sampler>
    void sampled(RayOutcome (*march)(const CpuRaycasterData&, const Sampler&, const Ray&, float),
                 const Sampler& sampler) const {
        tiles([&] {
            return [this, march, sampler](const Ray& ray, float jitter) { return march(data, sampler, ray, jitter); };
        });
    }

    template <class Sampler, FilterKind filter>
    void with_filter(const Sampler& sampler) const {
        switch (data.optics) {
        case Optics::emission_absorption: with_model<Optics::emission_absorption, Sampler, filter>(sampler); break;
        case Optics::absorption: with_model<Optics::absorption, Sampler, filter>(sampler); break;
        case Optics::emission: with_model<Optics::emission, Sampler, filter>(sampler); break;
        case Optics::maximum_intensity: sampled(&march_extremum<Sampler, filter, true>, sampler); break;
        case Optics::minimum_intensity: sampled(&march_extremum<Sampler, filter, false>, sampler); break;
        case Optics::average_intensity: sampled(&march_average<Sampler, filter>, sampler); break;
        case Optics::additive: sampled(&march_additive<Sampler, filter>, sampler); break;
        case Optics::isosurface:
            with_constant(data.shading.has_value(), [&](auto shaded) {
                tiles([&] {
                    return [this, sampler](const Ray& ray, float jitter) {
                        return march_isosurfaces<Sampler, filter, decltype(shaded)::value>(data, sampler, terms, ray,
                                                                                           jitter);
                    };
                });
            });
            break;
        }
    }

    template <class Sampler>
    void with_sampler(const Sampler& sampler) const {
        switch (data.filter_kind) {
        case FilterKind::nearest: with_filter<Sampler, FilterKind::nearest>(sampler); break;
        case FilterKind::trilinear: with_filter<Sampler, FilterKind::trilinear>(sampler); break;
        case FilterKind::cubic: with_filter<Sampler, FilterKind::cubic>(sampler); break;
        }
    }

    template <class Voxel>
    void with_voxels(const Voxel* voxels) const {
        with_sampler(FlatSampler<Voxel>{voxels, data.gradient_voxels(), &data.grid, data.cubic});
    }

    template <class Voxel>
    void with_bricks() const {
        with_sampler(
            BrickSampler<Voxel>(*data.bricks, data.grid.dims, data.cubic, data.plan.gradients, bricks_per_tile));
    }

    void run() const {
        if (data.kernel.packets) {
            const PacketFrame frame{data, terms, rays, glm::vec3(settings.background)};
            render_tiles(
                settings, options,
                [&](const PixelRect& rect, TileCounts& counts) { march_tile_packets(frame, rect, image, counts); },
                counters);
            return;
        }
        if (data.bricks) {
            switch (data.bricks->type()) {
            case ScalarType::uint8: with_bricks<std::uint8_t>(); break;
            case ScalarType::uint16: with_bricks<std::uint16_t>(); break;
            case ScalarType::int16: with_bricks<std::int16_t>(); break;
            case ScalarType::float32: with_bricks<float>(); break;
            }
            return;
        }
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
                                          const std::optional<TransferFunction2D>& function_2d,
                                          const std::optional<GradientOpacity>& gradient_opacity) {
    require_same_transfer_function_kind(data_->scene.transfer_function_2d.has_value(),
                                        data_->scene.gradient_opacity.has_value(), function_2d, gradient_opacity,
                                        RendererKind::cpu);
    if (data_->scene.sampling_max_error) {
        // The error budget's step and pilot depend on the transfer function: planned again from the start.
        Scene edited = data_->scene;
        edited.transfer_function = function;
        edited.transfer_function_2d = function_2d;
        edited.gradient_opacity = gradient_opacity;
        data_ = std::make_unique<CpuRaycasterData>(edited, data_->forcing);  // throws before replacing anything
        cpu::refine_sampling_by_pilot(*this, *data_, edited);
        return;
    }
    // Checks the edit before it changes anything: a refusal leaves this renderer as it was.
    data_->set_transfer_functions(function, function_2d, gradient_opacity);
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
    const CameraRays rays = CameraRays(camera, settings.width, settings.height).in_frame_of(*data_->volume_grid);
    Image image(settings.width, settings.height);
    if (options.depth)
        options.depth->assign(static_cast<std::size_t>(settings.width) * settings.height,
                              std::numeric_limits<float>::infinity());
    FrameCounters counters;
    const int threads = options.threads > 0 ? options.threads : detail::max_concurrency();
    int bricks_per_tile = 1;
    if (data_->bricks) {
        // Each thread's tile holds at least one brick of values (and one of gradients) pinned: the cache must hold
        // as many at once, or a tile would find no brick to evict.
        const BrickedVolume& bricks = *data_->bricks;
        const std::uint64_t per_thread =
            bricks.brick_bytes() + (data_->plan.gradients ? bricks.gradient_brick_bytes() : 0);
        if (per_thread * static_cast<std::uint64_t>(threads) > bricks.budget_bytes())
            throw Error("memory budget of " + std::to_string(bricks.budget_bytes() >> 10) + " KiB holds fewer bricks " +
                        "than " + std::to_string(threads) + " threads use at once (" +
                        std::to_string(per_thread >> 10) + " KiB each): raise --max-memory or lower --threads");
        // Up to half the budget pinned by the tiles (each keeps the bricks its rays last crossed), the rest for the
        // cache to keep bricks that tiles let go of.
        bricks_per_tile = static_cast<int>(
            std::clamp<std::uint64_t>(bricks.budget_bytes() / 2 / (per_thread * static_cast<std::uint64_t>(threads)), 1,
                                      BrickSampler<std::uint8_t>::max_pinned));
    }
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
        Frame{
            *data_, rays,     settings,       options, terms, preclassified, data_->pre_classified() ? nullptr : light,
            image,  counters, bricks_per_tile}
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
        stats->kernel = data_->kernel.description;
        stats->lanes = data_->kernel.lanes;
        stats->stages = data_->stages;
        if (data_->bricks) stats->bricks = data_->bricks->cache_stats();
        stats->stages.insert(stats->stages.end(), frame_stages.begin(), frame_stages.end());
    }
    return image;
}

Image render_cpu(const Scene& scene, const RenderOptions& options, RenderStats* stats) {
    const CpuRaycaster raycaster(scene);
    return raycaster.render(resolve_camera(scene), scene.image, options, stats);
}

}  // namespace volren
