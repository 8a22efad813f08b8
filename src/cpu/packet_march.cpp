// The SIMD packet kernel (packet_march.h), compiled by Google Highway once per x86 target (SSE4, AVX2, AVX-512) and
// picked at run time for the machine it runs on.
//
// Bit-identity with the scalar kernel rests on three things: every lane evaluates the scalar code's expressions
// in the same order (the trilinear lerps along x, then y, then z; the table index; Blinn-Phong; "over"); no
// multiply-add is fused (this file is compiled with -ffp-contract=off, and only Mul and Add are used, never
// MulAdd, whereas the scalar build targets baseline x86-64, which has no FMA); and what the lanes do not compute
// in step (a ray's first, jittered sample and its last, shortened one, macrocell look-ups, termination) is done
// by the scalar code itself, per lane, between packet steps.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "packet_march.cpp"
// Not compiled for SSSE3 (a CPU with SSSE3 but not SSE4 takes the scalar kernel): one target less to build.
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS HWY_SSSE3
#endif
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>

#include "packet_march.h"

HWY_BEFORE_NAMESPACE();
namespace volren::cpu::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// The widest x86 vector holds 16 floats (AVX-512).
constexpr int max_lanes = 16;

template <class Voxel, bool shaded, bool grey>
class PacketMarcher {
    using D = hn::ScalableTag<float>;
    using DI = hn::RebindToSigned<D>;
    using DU = hn::RebindToUnsigned<D>;
    using V = hn::Vec<D>;
    using VI = hn::Vec<DI>;
    using Classifier = PostClassifier<FlatSampler<Voxel>, FilterKind::trilinear, shaded, ByGradient::none, false, grey>;
    using Colour = typename Classifier::Colour;

public:
    PacketMarcher(const PacketFrame& frame, const Voxel* voxels, const PixelRect& rect, Image& image,
                  TileCounts& counts)
        : frame_(frame),
          data_(frame.data),
          voxels_(voxels),
          classify_{frame.data,
                    FlatSampler<Voxel>{voxels, frame.data.gradient_voxels(), &frame.data.grid, frame.data.cubic},
                    frame.terms, nullptr},
          rect_(rect),
          image_(image),
          counts_(counts),
          lanes_(static_cast<int>(hn::Lanes(D()))),
          pixel_count_((rect.x1 - rect.x0) * (rect.y1 - rect.y0)) {}

    void run() {
        for (int lane = 0; lane < lanes_; ++lane) {
            busy_[lane] = false;
            n_[lane] = 0;
            until_[lane] = 0;
            start_x_[lane] = start_y_[lane] = start_z_[lane] = 0.0f;
            delta_x_[lane] = delta_y_[lane] = delta_z_[lane] = 0.0f;
            red_[lane] = green_[lane] = blue_[lane] = opacity_[lane] = 0.0f;
            attend(lane);
        }
        const D d;
        const DI di;
        const V termination = hn::Set(d, data_.early_termination);
        while (true) {
            const auto active = hn::And(hn::RebindMask(d, hn::Lt(hn::Load(di, n_), hn::Load(di, until_))),
                                        hn::Lt(hn::Load(d, opacity_), termination));
            if (hn::AllFalse(d, active)) break;  // attend() leaves every busy lane active: none is left
            step(active);
            // Lanes that reached their next look-up, their last sample or the termination threshold, and idle lanes
            // while rays are left, go back to the scalar code.
            const auto still = hn::And(hn::RebindMask(d, hn::Lt(hn::Load(di, n_), hn::Load(di, until_))),
                                       hn::Lt(hn::Load(d, opacity_), termination));
            if (!hn::AllTrue(d, still)) {
                alignas(64) std::uint8_t bits[8] = {};
                hn::StoreMaskBits(d, still, bits);
                for (int lane = 0; lane < lanes_; ++lane)
                    if (!((bits[lane / 8] >> (lane % 8)) & 1) && (busy_[lane] || next_pixel_ < pixel_count_))
                        attend(lane);
            }
        }
    }

private:
    /// One sample on every active lane: reconstruct, classify, shade and composite, exactly as
    /// PostClassifier::operator() and Accumulator<emission_absorption>::add do for one ray.
    template <class Mask>
    [[gnu::always_inline]] void step(const Mask& active) {
        const D d;
        const DI di;
        const DU du;
        const SampleGrid& grid = data_.grid;
        const VI n = hn::Load(di, n_);
        const V position = hn::ConvertTo(d, n);
        // lattice.start + lattice.delta * n, clamped into the grid (locate<trilinear>).
        auto coordinate = [&](const float* start, const float* delta, float max_position, int max_base, V& fraction) {
            V p = hn::Add(hn::Load(d, start), hn::Mul(hn::Load(d, delta), position));
            p = hn::Min(hn::Max(p, hn::Zero(d)), hn::Set(d, max_position));
            const VI lower = hn::Min(hn::ConvertTo(di, p), hn::Set(di, max_base));
            fraction = hn::Sub(p, hn::ConvertTo(d, lower));
            return lower;
        };
        V fx, fy, fz;
        const VI lx = coordinate(start_x_, delta_x_, grid.max_position.x, grid.max_base.x, fx);
        const VI ly = coordinate(start_y_, delta_y_, grid.max_position.y, grid.max_base.y, fy);
        const VI lz = coordinate(start_z_, delta_z_, grid.max_position.z, grid.max_base.z, fz);
        const VI base = hn::Add(hn::Add(lx, hn::Mul(ly, hn::Set(di, static_cast<std::int32_t>(grid.row)))),
                                hn::Mul(lz, hn::Set(di, static_cast<std::int32_t>(grid.slice))));
        const VI sy = hn::Set(di, static_cast<std::int32_t>(grid.stride_y));
        const VI sz = hn::Set(di, static_cast<std::int32_t>(grid.stride_z));
        const VI b10 = hn::Add(base, sy), b01 = hn::Add(base, sz), b11 = hn::Add(b01, sy);

        auto lerp = [&](const V& lo, const V& hi, const V& f) { return hn::Add(lo, hn::Mul(hn::Sub(hi, lo), f)); };
        // Trilinear in the order of reconstruct_trilinear: along x, then y, then z.
        auto trilinear = [&](const V& c00, const V& c10, const V& c01, const V& c11) {
            return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
        };
        V value;
        if constexpr (std::is_same_v<Voxel, std::uint8_t>) {
            // The voxel pair along x as the low two bytes of a 32-bit read at the voxel's byte offset. The read is
            // moved back to end at the buffer's last byte where it would pass it, and the lanes shifted to match.
            const VI last_word = hn::Set(di, static_cast<std::int32_t>(grid.slice * grid.dims.z) - 4);
            const auto* words = reinterpret_cast<const std::int32_t*>(voxels_);
            const int x_shift = 8 * static_cast<int>(grid.stride_x);
            auto pair_along_x = [&](const VI& offset) {
                const VI read_at = hn::Min(offset, last_word);
                const auto word = hn::BitCast(du, hn::GatherOffset(di, words, read_at));
                const auto shift = hn::BitCast(du, hn::ShiftLeft<3>(hn::Sub(offset, read_at)));
                const VI pair = hn::BitCast(di, hn::Shr(word, shift));
                const V lower = hn::ConvertTo(d, hn::And(pair, hn::Set(di, 0xff)));
                const V upper = hn::ConvertTo(d, hn::And(hn::ShiftRightSame(pair, x_shift), hn::Set(di, 0xff)));
                return lerp(lower, upper, fx);
            };
            value = trilinear(pair_along_x(base), pair_along_x(b10), pair_along_x(b01), pair_along_x(b11));
        } else {
            const VI sx = hn::Set(di, static_cast<std::int32_t>(grid.stride_x));
            auto along_x = [&](const VI& at) {
                return lerp(hn::GatherIndex(d, voxels_, at), hn::GatherIndex(d, voxels_, hn::Add(at, sx)), fx);
            };
            value = trilinear(along_x(base), along_x(b10), along_x(b01), along_x(b11));
        }
        auto take = active;
        if constexpr (std::is_floating_point_v<Voxel>) {
            // A reconstruction touching a NaN or Inf voxel is transparent (and must not index the table).
            const auto finite = hn::IsFinite(value);
            take = hn::And(take, finite);
            value = hn::IfThenElseZero(finite, value);
        }
        // ClassificationTable::lookup: the nearest entry, clamped at both ends.
        const TableIndex mapping = data_.table_1d->index_mapping();
        V entry_position =
            hn::Add(hn::Mul(hn::Sub(value, hn::Set(d, mapping.minimum)), hn::Set(d, mapping.scale)), hn::Set(d, 0.5f));
        entry_position = hn::Min(hn::Max(entry_position, hn::Zero(d)), hn::Set(d, mapping.last));
        const VI entry_index = hn::ShiftLeft<2>(hn::ConvertTo(di, entry_position));
        const float* entries = &data_.table_1d->entry(0).r;
        const V alpha = hn::GatherIndex(d, entries + 3, entry_index);
        take = hn::And(take, hn::Not(hn::Le(alpha, hn::Zero(d))));
        if (hn::AllFalse(d, take)) return advance(active);
        V red = hn::GatherIndex(d, entries, entry_index), green = red, blue = red;
        if constexpr (!grey) {
            green = hn::GatherIndex(d, entries + 1, entry_index);
            blue = hn::GatherIndex(d, entries + 2, entry_index);
        }
        if constexpr (shaded) {
            const float* gradients = &data_.gradients()[0].x;
            const VI sx3 = hn::Set(di, 3 * static_cast<std::int32_t>(grid.stride_x));
            auto gradient_component = [&](int component) {
                const float* channel = gradients + component;
                auto along_x = [&](const VI& at) {
                    const VI at3 = hn::Add(hn::Add(at, at), at);
                    return lerp(hn::GatherIndex(d, channel, at3), hn::GatherIndex(d, channel, hn::Add(at3, sx3)), fx);
                };
                return trilinear(along_x(base), along_x(b10), along_x(b01), along_x(b11));
            };
            const V gx = gradient_component(0), gy = gradient_component(1), gz = gradient_component(2);
            V scale, specular;
            light(gx, gy, gz, scale, specular);
            const V one = hn::Set(d, 1.0f);
            red = hn::Min(hn::Add(hn::Mul(red, scale), specular), one);
            if constexpr (!grey) {
                green = hn::Min(hn::Add(hn::Mul(green, scale), specular), one);
                blue = hn::Min(hn::Add(hn::Mul(blue, scale), specular), one);
            }
        }
        // "over", front to back: C += (1 - A) c alpha, A += (1 - A) alpha.
        const V opacity = hn::Load(d, opacity_);
        const V transparency = hn::Sub(hn::Set(d, 1.0f), opacity);
        auto composite = [&](float* channel, const V& colour) {
            const V c = hn::Load(d, channel);
            hn::Store(hn::IfThenElse(take, hn::Add(c, hn::Mul(transparency, hn::Mul(colour, alpha))), c), d, channel);
        };
        composite(red_, red);
        if constexpr (!grey) {
            composite(green_, green);
            composite(blue_, blue);
        }
        hn::Store(hn::IfThenElse(take, hn::Add(opacity, hn::Mul(transparency, alpha)), opacity), d, opacity_);
        advance(active);
    }

    template <class Mask>
    [[gnu::always_inline]] void advance(const Mask& active) {
        const D d;
        const DI di;
        const VI n = hn::Load(di, n_);
        hn::Store(hn::IfThenElse(hn::RebindMask(di, active), hn::Add(n, hn::Set(di, 1)), n), di, n_);
        counts_.samples += hn::CountTrue(d, active);
    }

    /// Blinn-Phong as light() in shading.h: the colour's scale and the additive specular term, per lane.
    [[gnu::always_inline]] void light(const V& gx, const V& gy, const V& gz, V& scale, V& specular) const {
        const D d;
        const DI di;
        const ShadingTerms& terms = frame_.terms;
        auto dot = [&](const V& x, const V& y, const V& z, const glm::vec3& w) {
            return hn::Add(hn::Add(hn::Mul(x, hn::Set(d, w.x)), hn::Mul(y, hn::Set(d, w.y))),
                           hn::Mul(z, hn::Set(d, w.z)));
        };
        const V length_squared = hn::Add(hn::Add(hn::Mul(gx, gx), hn::Mul(gy, gy)), hn::Mul(gz, gz));
        const auto has_normal = hn::And(hn::Gt(length_squared, hn::Zero(d)), hn::IsFinite(length_squared));
        const V inverse = hn::Div(hn::Set(d, -1.0f), hn::Sqrt(length_squared));
        V nx = hn::Mul(gx, inverse), ny = hn::Mul(gy, inverse), nz = hn::Mul(gz, inverse);
        const auto away = hn::Lt(dot(nx, ny, nz, terms.to_viewer), hn::Zero(d));  // two-sided: face the viewer
        nx = hn::IfThenElse(away, hn::Neg(nx), nx);
        ny = hn::IfThenElse(away, hn::Neg(ny), ny);
        nz = hn::IfThenElse(away, hn::Neg(nz), nz);
        const V diffuse = hn::Max(dot(nx, ny, nz, terms.to_light), hn::Zero(d));
        const V specular_base = hn::Max(dot(nx, ny, nz, terms.halfway), hn::Zero(d));
        // specular_term: the table read with linear interpolation (choose_kernel keeps powf's shininess scalar).
        const V table_position =
            hn::Mul(hn::Min(specular_base, hn::Set(d, 1.0f)), hn::Set(d, static_cast<float>(specular_table_intervals)));
        const VI below = hn::Min(hn::ConvertTo(di, table_position), hn::Set(di, specular_table_intervals - 1));
        const V fraction = hn::Sub(table_position, hn::ConvertTo(d, below));
        const float* table = terms.specular_table.data();
        const V at_below = hn::GatherIndex(d, table, below);
        const V at_above = hn::GatherIndex(d, table + 1, below);
        V highlight = hn::Add(at_below, hn::Mul(fraction, hn::Sub(at_above, at_below)));
        if (!(terms.specular > 0.0f)) highlight = hn::Zero(d);
        highlight = hn::IfThenElseZero(hn::Gt(specular_base, hn::Zero(d)), highlight);
        scale =
            hn::IfThenElse(has_normal, hn::Add(hn::Set(d, terms.ambient), hn::Mul(hn::Set(d, terms.diffuse), diffuse)),
                           hn::Set(d, terms.ambient + terms.diffuse));
        specular = hn::IfThenElseZero(has_normal, highlight);
    }

    /// The scalar code's part of a lane's ray: it takes the tile's next ray when the lane is free, finishes a ray
    /// that is done, passes over empty macrocells, and takes the last (shortened) sample; it returns when the lane
    /// can take packet steps from n up to until, or is idle because the tile has no rays left.
    void attend(int lane) {
        while (true) {
            if (!busy_[lane]) {
                until_[lane] = 0;
                if (next_pixel_ == pixel_count_) return;
                start_ray(lane, next_pixel_++);
                continue;
            }
            const RayLattice& lattice = lattices_[lane];
            const int n = n_[lane];
            // A ray whose last sample made it opaque ended, it was not stopped early (as march_points counts it).
            if (n >= lattice.count) {
                finish(lane);
                continue;
            }
            if (opacity_[lane] >= data_.early_termination) {  // samples n.. are not taken
                ++counts_.terminated;
                finish(lane);
                continue;
            }
            const glm::vec3 p = lattice.start + lattice.delta * static_cast<float>(n);
            if (const int next = cells_[lane].next_sample(n, p); next != n) {
                counts_.skipped += static_cast<std::uint64_t>(next - n);
                n_[lane] = next;
                continue;
            }
            const bool shortened = lattice.last_fraction < 1.0f;
            if (n + 1 == lattice.count && shortened) {
                ++counts_.samples;
                BasicSample<Colour> sample;
                if (classify_(p, sample)) add(lane, shorten(sample, lattice.last_fraction));
                n_[lane] = n + 1;
                continue;
            }
            until_[lane] = std::min(cells_[lane].checked_until(), lattice.count - (shortened ? 1 : 0));
            return;
        }
    }

    void start_ray(int lane, int pixel) {
        const int width = rect_.x1 - rect_.x0;
        const int x = rect_.x0 + pixel % width, y = rect_.y0 + pixel / width;
        const float jitter = data_.jitter ? pixel_jitter(x, y) : 0.0f;
        const auto lattice = make_lattice(data_, frame_.rays.pixel_ray(x, y), jitter);
        if (!lattice) {
            image_.at(x, y) = pixel_colour(glm::vec4(0.0f), frame_.background);
            return;
        }
        ++counts_.rays;
        busy_[lane] = true;
        x_[lane] = x;
        y_[lane] = y;
        lattices_[lane] = *lattice;
        cells_[lane] = CellWalk(data_, lattices_[lane]);
        n_[lane] = lattice->first;
        start_x_[lane] = lattice->start.x, start_y_[lane] = lattice->start.y, start_z_[lane] = lattice->start.z;
        delta_x_[lane] = lattice->delta.x, delta_y_[lane] = lattice->delta.y, delta_z_[lane] = lattice->delta.z;
        red_[lane] = green_[lane] = blue_[lane] = opacity_[lane] = 0.0f;
        if (lattice->lead_length > 0.0) {  // the first, partial segment before point `first` (march_points)
            ++counts_.samples;
            BasicSample<Colour> sample;
            if (classify_(lattice->lead_point(), sample))
                add(lane, shorten(sample, static_cast<float>(lattice->lead_length / data_.step_world)));
        }
    }

    void add(int lane, const BasicSample<Colour>& sample) {
        Accumulator<Optics::emission_absorption, Colour> accumulator;
        if constexpr (grey) accumulator.colour = red_[lane];
        else accumulator.colour = glm::vec3(red_[lane], green_[lane], blue_[lane]);
        accumulator.opacity = opacity_[lane];
        accumulator.add(sample.colour, sample.alpha);
        glm::vec3 colour(accumulator.colour);
        red_[lane] = colour.r, green_[lane] = colour.g, blue_[lane] = colour.b;
        opacity_[lane] = accumulator.opacity;
    }

    void finish(int lane) {
        const glm::vec3 colour = grey ? glm::vec3(red_[lane]) : glm::vec3(red_[lane], green_[lane], blue_[lane]);
        image_.at(x_[lane], y_[lane]) = pixel_colour(glm::vec4(colour, opacity_[lane]), frame_.background);
        busy_[lane] = false;
        until_[lane] = 0;
        opacity_[lane] = 0.0f;
    }

    const PacketFrame& frame_;
    const CpuRaycasterData& data_;
    const Voxel* voxels_;
    Classifier classify_;
    PixelRect rect_;
    Image& image_;
    TileCounts& counts_;
    int lanes_;
    int pixel_count_;
    int next_pixel_ = 0;

    // Per lane, structure of arrays: what the packet steps read and write.
    alignas(64) std::int32_t n_[max_lanes];      ///< the next lattice sample
    alignas(64) std::int32_t until_[max_lanes];  ///< packet steps may take samples before it (0: the lane is idle)
    alignas(64) float start_x_[max_lanes], start_y_[max_lanes], start_z_[max_lanes];
    alignas(64) float delta_x_[max_lanes], delta_y_[max_lanes], delta_z_[max_lanes];
    alignas(64) float red_[max_lanes], green_[max_lanes], blue_[max_lanes], opacity_[max_lanes];
    // Per lane, what only the scalar code reads.
    bool busy_[max_lanes];
    int x_[max_lanes], y_[max_lanes];
    RayLattice lattices_[max_lanes];
    CellWalk cells_[max_lanes];
};

void MarchTile(const PacketFrame& frame, const PixelRect& rect, Image& image, TileCounts& counts) {
    const CpuRaycasterData& data = frame.data;
    auto run = [&](const auto* voxels, auto shaded, auto grey) {
        using Voxel = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
        PacketMarcher<Voxel, decltype(shaded)::value, decltype(grey)::value>(frame, voxels, rect, image, counts).run();
    };
    auto with_voxels = [&](auto shaded, auto grey) {
        if (data.volume->type() == ScalarType::uint8) run(data.volume->data<std::uint8_t>().data(), shaded, grey);
        else run(data.float_voxels(), shaded, grey);
    };
    auto with_grey = [&](auto shaded) {
        if (data.plan.colour_channels == 1) with_voxels(shaded, std::true_type{});
        else with_voxels(shaded, std::false_type{});
    };
    if (data.shading) with_grey(std::true_type{});
    else with_grey(std::false_type{});
}

int LaneCount() {
    return static_cast<int>(hn::Lanes(hn::ScalableTag<float>()));
}

}  // namespace volren::cpu::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace volren::cpu {

HWY_EXPORT(MarchTile);
HWY_EXPORT(LaneCount);

namespace {

/// The Highway target the dispatcher picks on this machine, by name.
std::string chosen_target() {
    const std::int64_t targets = hwy::SupportedTargets() & HWY_TARGETS;
    return targets ? hwy::TargetName(targets & -targets) : "none";
}

/// Why the packet kernel does not march this frame, or an empty string.
std::string scalar_reason(const CpuRaycasterData& data, bool shadowed) {
    if (data.optics != Optics::emission_absorption) return "the optical model is not emission_absorption";
    if (data.classification != Classification::post) return "the classification is not post";
    if (data.table_2d) return "the transfer function is two-dimensional";
    if (data.gradient_opacity) return "gradient opacity is not in the packet kernel";
    if (data.filter_kind != FilterKind::trilinear) return "the filter is not trilinear";
    if (data.bricks) return "the volume is read in place, in bricks: the packet kernel reads a volume in memory";
    if (shadowed) return "shadows are not in the packet kernel";
    if (data.shading && data.shading->shininess > specular_table_max_shininess)
        return "the shininess is above the specular table's 256";
    // 32-bit lane offsets: voxel indices, three per voxel for gradients, fit an int32.
    const double voxels = static_cast<double>(data.grid.slice) * data.grid.dims.z;
    if (voxels * (data.shading ? 3.0 : 1.0) > static_cast<double>(std::numeric_limits<std::int32_t>::max() - 16))
        return "the volume has too many voxels for 32-bit lane offsets";
    if (voxels < 4) return "the volume has fewer than 4 voxels";
    const std::int64_t targets = hwy::SupportedTargets() & HWY_TARGETS;
    if (!(targets & (HWY_AVX3 | HWY_AVX2 | HWY_SSE4))) return "this CPU has no SSE4, AVX2 or AVX-512";
    return {};
}

}  // namespace

KernelChoice choose_kernel(const CpuRaycasterData& data, bool shadowed, bool force_scalar) {
    const std::string reason = force_scalar ? "forced" : scalar_reason(data, shadowed);
    if (!reason.empty()) return {false, 1, "scalar (" + reason + ")"};
    const int lanes = HWY_DYNAMIC_DISPATCH(LaneCount)();
    return {true, lanes, "packets of " + std::to_string(lanes) + " rays (" + chosen_target() + ")"};
}

void march_tile_packets(const PacketFrame& frame, const PixelRect& rect, Image& image, TileCounts& counts) {
    HWY_DYNAMIC_DISPATCH(MarchTile)(frame, rect, image, counts);
}

}  // namespace volren::cpu
#endif  // HWY_ONCE
