#pragma once
// Internal: one ray's sample lattice, empty-space walk, classification and compositing, shared by the scalar
// kernels (raycaster.cpp) and the SIMD packet kernel (packet_march.cpp), which must give the same image.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>

#include <glm/geometric.hpp>

#include <volren/core/classification_table.h>
#include <volren/core/cut_region.h>
#include <volren/core/ray.h>
#include <volren/core/transfer_function_2d.h>

#include "light_volume.h"
#include "macrocells.h"
#include "raycaster_data.h"
#include "reconstruction.h"
#include "shading.h"
#include "voxel_sampler.h"

namespace volren::cpu {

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
    const float alpha = opacity_over(full.alpha, fraction);
    return {full.colour * (alpha / full.alpha), alpha};
}

struct RayOutcome {
    glm::vec4 rgba{0.0f};
    /// World distance along the ray from its origin to the first isosurface hit (optics isosurface), else +inf.
    float depth = std::numeric_limits<float>::infinity();
    std::uint64_t samples = 0;
    std::uint64_t skipped = 0;
    bool entered = false;
    bool terminated = false;
};

/// The lattice of one ray: samples at t_first + n*step (first <= n < count), plus a leading sample at t_lead for
/// the part of the interval before the first of them (the jittered lattice's offset, or the part from a cut to the
/// next lattice point). Segment lengths add up to the interval rendered exactly: the chord through the volume, or
/// its part inside the scene's cut (cut_region.h). The lattice itself is the uncut one, anchored at the volume's
/// face, so that a cut never moves a sample.
struct RayLattice {
    Ray index_ray;                      ///< index space; t measures world distance
    double t_lead = 0.0;                ///< where the interval rendered begins, and its leading sample
    double t_first = 0.0;               ///< lattice point 0
    double lead_length = 0.0;           ///< world length from t_lead to lattice point `first` (or the interval's end)
    int first = 0;                      ///< the first lattice point inside the interval (0 without a cut)
    int count = 0;                      ///< lattice points first .. count - 1 are sampled
    float last_fraction = 1.0f;         ///< length of the last lattice segment over the step
    glm::vec3 start{0.0f};              ///< index-space position of t_first (lattice point 0)
    glm::vec3 delta{0.0f};              ///< index-space step
    glm::vec3 lead_end{0.0f};           ///< where the leading segment ends: point `first`, or the interval's end
    glm::dvec3 inverse_direction{0.0};  ///< 1 / index_ray.direction (inf where a component is 0)

    glm::vec3 lead_point() const { return glm::vec3(index_ray.origin + index_ray.direction * t_lead); }
};

/// A lattice's last segment shorter than 1e-9 steps is no segment: its sliver of length goes to the one before it.
inline constexpr double lattice_sliver = 1e-9;

inline std::optional<RayLattice> make_lattice(const CpuRaycasterData& data, const Ray& world_ray, float jitter) {
    RayLattice lattice;
    lattice.index_ray = Ray{(world_ray.origin - data.origin) / data.spacing, world_ray.direction / data.spacing};
    const auto interval = intersect_box(lattice.index_ray, glm::dvec3(0.0), glm::dvec3(data.grid.dims - 1));
    if (!interval) return std::nullopt;
    const double chord = interval->t_exit - interval->t_enter;
    if (!(chord > 0.0)) return std::nullopt;
    const double step = data.step_world;
    lattice.t_lead = interval->t_enter;
    lattice.lead_length = std::min(static_cast<double>(jitter) * step, chord);
    lattice.t_first = lattice.t_lead + lattice.lead_length;
    std::optional<RayInterval> kept;
    if (!data.cut.empty()) {
        kept = cut_interval(lattice.index_ray, *interval, data.cut);
        if (!kept || !(kept->t_exit - kept->t_enter > 0.0)) return std::nullopt;
        // A ray the cut does not shorten is marched exactly as without a cut (the same arithmetic, bit for bit).
        if (kept->t_enter == interval->t_enter && kept->t_exit == interval->t_exit) kept.reset();
    }
    // The lattice points up to the interval's end, `beyond_first` past point 0, and the last segment's length. The
    // constructor bounds chord / step by max_samples_per_ray, so the count fits an int. Where the interval is
    // (within rounding) a whole number of steps, the quotient can round up past it and leave a last segment of
    // length 0 or a few ulps (or even below 0): no such segment is marched, its sliver of length goes to the segment
    // before it (a relative change below 1e-9 of that segment).
    const double beyond_first = kept ? kept->t_exit - lattice.t_first : chord - lattice.lead_length;
    lattice.count = beyond_first > 0.0 ? static_cast<int>(std::max(1.0, std::ceil(beyond_first / step))) : 0;
    double last_length = beyond_first - static_cast<double>(lattice.count - 1) * step;
    if (lattice.count > 1 && last_length <= lattice_sliver * step) {
        --lattice.count;
        last_length += step;
    }
    if (kept) {
        // The part [a, b] of the chord inside the cut, on the uncut lattice: the first lattice point at or after a,
        // a leading segment from a to it, and the last point before b with the segment up to b (as at the faces).
        const double a = kept->t_enter, b = kept->t_exit;
        lattice.first = a > lattice.t_first ? static_cast<int>(std::ceil((a - lattice.t_first) / step)) : 0;
        lattice.t_lead = a;
        if (lattice.first >= lattice.count) {  // no lattice point inside: one segment from a to b
            lattice.first = lattice.count;
            lattice.lead_length = b - a;
        } else {
            // Rounding can put point `first` an ulp before a: then there is no leading segment.
            const double to_first = lattice.t_first + static_cast<double>(lattice.first) * step - a;
            lattice.lead_length = to_first > lattice_sliver * step ? to_first : 0.0;
        }
    }
    lattice.last_fraction = static_cast<float>(std::clamp(last_length / step, 0.0, 1.0));
    lattice.start = glm::vec3(lattice.index_ray.origin + lattice.index_ray.direction * lattice.t_first);
    lattice.delta = glm::vec3(lattice.index_ray.direction * step);
    lattice.lead_end = lattice.first < lattice.count
                           ? lattice.start + lattice.delta * static_cast<float>(lattice.first)
                           : glm::vec3(lattice.index_ray.origin +
                                       lattice.index_ray.direction * (lattice.t_lead + lattice.lead_length));
    for (int axis = 0; axis < 3; ++axis) {
        const double d = lattice.index_ray.direction[axis];
        lattice.inverse_direction[axis] = d != 0.0 ? 1.0 / d : std::numeric_limits<double>::infinity();
    }
    return lattice;
}

/// ceil(x) as an int for |x| < 2^31 (the callers clamp): std::ceil is a libm call on baseline x86-64 (no SSE4.1).
inline int ceil_to_int(double x) {
    const int truncated = static_cast<int>(x);  // towards zero: the ceiling already for x <= 0
    return truncated + (static_cast<double>(truncated) < x);
}

/// Empty-space skipping along one ray, looking a macrocell up once per cell the ray crosses rather than once per
/// sample: after a sample in a non-empty cell, the samples before the ray leaves that cell are taken unchecked.
/// (Were rounding to put the last of them just across the face in an empty cell, it would still classify as
/// transparent: an empty cell's recorded range covers every reconstruction within a voxel of it. The image is the
/// same as with a look-up per sample.)
class CellWalk {
public:
    CellWalk() = default;
    CellWalk(const CpuRaycasterData& data, const RayLattice& lattice)
        : grid_(&data.macrocells),
          start_(lattice.start),
          delta_(lattice.delta),
          count_(lattice.count),
          skipping_(!data.macrocells.empty()) {
        // Where the ray crosses the plane index = 8 b along an axis, as a lattice coordinate (samples from t_first,
        // in steps): (8 b - origin) / direction, less t_first, over the step, written as b * scale + offset so
        // that a look-up costs a multiply-add per axis. An axis the ray runs parallel to is never crossed (+inf).
        // Rounding moves a crossing by a few ulps: enter_cell keeps a step of margin.
        const double per_step = 1.0 / data.step_world;
        for (int axis = 0; axis < 3; ++axis) {
            const double inverse = lattice.inverse_direction[axis];
            towards_positive_[axis] = inverse > 0.0;
            // A direction component below 1e-30 moves the ray less than 1e-21 voxels over any lattice: parallel
            // (and bound * scale must not overflow to inf - inf).
            if (!(std::abs(inverse) < 1e30)) {
                exit_scale_[axis] = 0.0;
                exit_offset_[axis] = std::numeric_limits<double>::infinity();
            } else {
                exit_scale_[axis] = MacrocellGrid::cell_size * inverse * per_step;
                exit_offset_[axis] = (-lattice.index_ray.origin[axis] * inverse - lattice.t_first) * per_step;
            }
        }
    }
    /// The lattice index from which to go on after sample n at p: n itself when n is to be taken, else the first
    /// sample past the empty block holding p (at most lattice.count).
    /// single_leap: return after one empty block (or one sample in an empty cell) instead of going on to the next:
    /// pre-integrated segments need it, as a segment may be passed over only when both its ends lie in one block of
    /// empty cells, or in adjacent ones, whose ranges overlap; point samples may be passed over whichever empty cell
    /// each lies in.
    template <bool single_leap = false>
    [[gnu::always_inline]] int next_sample(int n, const glm::vec3& p) {  // p: the lattice's sample n
        return !skipping_ || n < checked_until_ ? n : enter_cell<single_leap>(n, p);
    }
    /// Samples before it need no look-up (every sample when not skipping).
    int checked_until() const { return skipping_ ? checked_until_ : std::numeric_limits<int>::max(); }

private:
    /// Where the ray leaves the block of `radius` macrocells around `cell` (the cell alone for radius 1), as a
    /// lattice coordinate: samples n < result lie inside the block (in exact arithmetic). Clamped to +-2^30, far past
    /// any lattice (at most 1e8 samples, ray_sampling.h), so that it converts to an int.
    [[gnu::always_inline]] double block_exit(const glm::ivec3& cell, int radius) const {
        double exit = std::numeric_limits<double>::infinity();
        for (int axis = 0; axis < 3; ++axis) {
            const int bound = towards_positive_[axis] ? cell[axis] + radius : cell[axis] - radius + 1;
            exit = std::min(exit, bound * exit_scale_[axis] + exit_offset_[axis]);
        }
        return std::clamp(exit, -1073741824.0, 1073741824.0);
    }

    /// Looks up the cell of sample n at p and of every sample the walk lands on after it, until one lies in a
    /// non-empty cell (returned, with checked_until_ set past that cell) or the lattice ends (count). This is the
    /// sequence of calls one per landing would make (between them the ray's opacity does not change, so no early
    /// termination can intervene), without the calls; single_leap stops after the first landing.
    template <bool single_leap>
    [[gnu::noinline]] int enter_cell(int n, glm::vec3 p) {
        while (true) {
            const glm::ivec3 cell = grid_->cell_of(p);
            const int radius = grid_->empty_radius(cell);
            if (radius == 0) {
                checked_until_ = std::max(n + 1, ceil_to_int(block_exit(cell, 1)));
                return n;
            }
            // Skipped samples must lie in the empty block with a step of margin: those in [n, last_inside] do.
            const int last_inside = ceil_to_int(block_exit(cell, radius)) - 2;
            n = last_inside >= n ? last_inside + 1 : n + 1;
            if (single_leap || n >= count_) return std::min(n, count_);
            p = start_ + delta_ * static_cast<float>(n);  // as the marching loops compute sample n
        }
    }

    const MacrocellGrid* grid_ = nullptr;
    glm::vec3 start_{0.0f};  ///< the lattice's first sample and step, index space
    glm::vec3 delta_{0.0f};
    double exit_scale_[3] = {};
    double exit_offset_[3] = {};
    bool towards_positive_[3] = {};
    int count_ = 0;
    bool skipping_ = false;
    int checked_until_ = 0;  ///< samples before it lie in a cell already found not empty
};

/// What a post-classified sample's gradient magnitude does to its classification.
enum class ByGradient {
    none,      ///< nothing: a 1D table
    table_2d,  ///< indexes the 2D table over (value, gradient magnitude)
    opacity,   ///< modulates the 1D table's opacity (gradient opacity: opacity_over)
};

// Post-classification: reconstruct the scalar (and gradient), look the table up, shade.
// grey: every colour of the (1D) transfer function is grey, so one channel is classified, shaded and composited.
// Sampler: where the voxels come from (voxel_sampler.h).
template <class Sampler, FilterKind filter, bool shaded, ByGradient by_gradient, bool shadowed, bool grey>
struct PostClassifier {
    using Colour = std::conditional_t<grey, float, glm::vec3>;
    using Voxel = typename Sampler::voxel_type;
    const CpuRaycasterData& data;
    Sampler sampler;
    ShadingTerms terms;
    const LightVolume* light;  ///< shadowed: the transmittance towards the light (eq. 3.7)

    [[gnu::always_inline]] bool operator()(const glm::vec3& p, BasicSample<Colour>& sample) const {
        const auto footprint = sampler.template locate<filter>(p);
        const float value = sampler.template value<filter>(footprint);
        // A reconstruction touching a NaN or Inf voxel is not finite: such a sample is transparent.
        if constexpr (std::is_floating_point_v<Voxel>)
            if (!std::isfinite(value)) return false;
        glm::vec4 entry;
        glm::vec3 gradient(0.0f);
        if constexpr (by_gradient == ByGradient::table_2d) {
            gradient = sampler.template gradient<filter>(footprint);
            entry = data.table_2d->lookup(value, glm::length(gradient));
        } else {
            entry = data.table_1d->lookup(value);
        }
        if (entry.a <= 0.0f) return false;
        if constexpr (by_gradient == ByGradient::opacity) {
            // The gradient only for a sample the value leaves visible.
            gradient = sampler.template gradient<filter>(footprint);
            entry.a = opacity_over(entry.a, data.gradient_opacity->lookup(glm::length(gradient)));
            if (entry.a <= 0.0f) return false;
        }
        Colour colour;
        if constexpr (grey) colour = entry.r;
        else colour = glm::vec3(entry);
        float light_transmittance = 1.0f;
        if constexpr (shadowed) light_transmittance = light->transmittance(p);
        if constexpr (shaded) {
            if constexpr (by_gradient == ByGradient::none) gradient = sampler.template gradient<filter>(footprint);
            colour = shade(colour, gradient, terms, light_transmittance);
        } else if constexpr (shadowed) {
            colour *= light_transmittance;
        }
        sample = {colour * entry.a, entry.a};
        return true;
    }
};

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

/// A pixel rectangle [x0, x1) x [y0, y1): one tile of the frame.
struct PixelRect {
    int x0, y0, x1, y1;
};

/// What the rays of one tile did, summed.
struct TileCounts {
    std::uint64_t rays = 0, samples = 0, skipped = 0, terminated = 0;
    void add(const RayOutcome& outcome) {
        rays += outcome.entered;
        samples += outcome.samples;
        skipped += outcome.skipped;
        terminated += outcome.terminated;
    }
};

/// The pixel of a ray's (associated colour, opacity) over the background.
inline glm::vec4 pixel_colour(const glm::vec4& rgba, const glm::vec3& background) {
    const float transparency = 1.0f - rgba.a;
    return glm::vec4(glm::vec3(rgba) + transparency * background, rgba.a);
}

}  // namespace volren::cpu
