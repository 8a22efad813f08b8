#pragma once
// Internal: reconstructing a voxel channel at a point in index space with nearest, trilinear or cubic filters.
//
// A "footprint" (which voxels, with which weights) is computed once per sample and reused for every channel read
// there (the scalar and its gradient), so the filter choice costs one set of weights per sample.

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

namespace volren::cpu {

/// Index-space geometry of a voxel grid.
struct SampleGrid {
    glm::ivec3 dims{1};
    glm::ivec3 max_base{0};        ///< largest lower-corner index per axis (dims - 2, or 0 on a 1-voxel axis)
    glm::vec3 max_position{0.0f};  ///< dims - 1
    std::size_t stride_x = 0;      ///< offset to the +x neighbour (0 on a 1-voxel axis, so it reads itself)
    std::size_t stride_y = 0;
    std::size_t stride_z = 0;
    std::size_t row = 0;    ///< dims.x
    std::size_t slice = 0;  ///< dims.x * dims.y

    explicit SampleGrid(glm::ivec3 grid_dims = glm::ivec3(1));
    /// The grid of a volume of grid_dims (the clamps above), addressed in a brick of padded^3 stored voxels: what a
    /// footprint located relative to the brick's first stored voxel indexes (bricked_volume.h).
    SampleGrid(glm::ivec3 grid_dims, int padded);
    std::size_t index(int i, int j, int k) const {
        return static_cast<std::size_t>(i) + row * static_cast<std::size_t>(j) + slice * static_cast<std::size_t>(k);
    }
};

inline SampleGrid::SampleGrid(glm::ivec3 grid_dims)
    : dims(grid_dims),
      max_base(glm::max(grid_dims - 2, glm::ivec3(0))),
      max_position(glm::vec3(grid_dims - 1)),
      stride_x(grid_dims.x > 1 ? 1 : 0),
      row(static_cast<std::size_t>(grid_dims.x)),
      slice(static_cast<std::size_t>(grid_dims.x) * static_cast<std::size_t>(grid_dims.y)) {
    stride_y = grid_dims.y > 1 ? row : 0;
    stride_z = grid_dims.z > 1 ? slice : 0;
}

inline SampleGrid::SampleGrid(glm::ivec3 grid_dims, int padded) : SampleGrid(grid_dims) {
    row = static_cast<std::size_t>(padded);
    slice = row * row;
    stride_y = grid_dims.y > 1 ? row : 0;
    stride_z = grid_dims.z > 1 ? slice : 0;
}

enum class FilterKind { nearest, trilinear, cubic };

/// Cubic weights w_n(t) = sum_m coefficients[n][m] t^(3-m) for the four voxels at offsets -1, 0, 1, 2.
struct CubicKernel {
    float coefficients[4][4];
};
// Uniform cubic B-spline: C2, non-negative weights, approximating (it smooths the voxels).
inline constexpr CubicKernel bspline_kernel{{{-1 / 6.0f, 3 / 6.0f, -3 / 6.0f, 1 / 6.0f},
                                             {3 / 6.0f, -6 / 6.0f, 0.0f, 4 / 6.0f},
                                             {-3 / 6.0f, 3 / 6.0f, 3 / 6.0f, 1 / 6.0f},
                                             {1 / 6.0f, 0.0f, 0.0f, 0.0f}}};
// Catmull-Rom spline: C1, interpolating, with negative lobes (can overshoot the voxel range by up to 25% per axis).
inline constexpr CubicKernel catmull_rom_kernel{
    {{-0.5f, 1.0f, -0.5f, 0.0f}, {1.5f, -2.5f, 0.0f, 1.0f}, {-1.5f, 2.0f, 0.5f, 0.0f}, {0.5f, -0.5f, 0.0f, 0.0f}}};

template <FilterKind kind>
struct Footprint;

template <>
struct Footprint<FilterKind::nearest> {
    std::size_t index;
};

template <>
struct Footprint<FilterKind::trilinear> {
    std::size_t base;
    glm::vec3 fraction;
};

template <>
struct Footprint<FilterKind::cubic> {
    std::array<std::size_t, 4> x, y, z;  ///< per-axis offsets (already multiplied by the axis stride)
    std::array<float, 4> wx, wy, wz;
};

// The per-sample functions below are always inlined: they run once or twice per sample, and GCC's inliner, left to
// itself in the raycaster's large kernels, calls some of them out of line (spilling every vector register around
// the call) and flips that choice with unrelated edits, moving a frame's cost by 10% (docs/vtk-race.md).

/// The footprint of position p (index space, clamped into the grid). Its voxel offsets count from voxel `origin`
/// (the first stored voxel of a brick; 0 for a whole volume in memory), in the grid's strides; the weights do not
/// depend on it.
template <FilterKind kind>
[[gnu::always_inline]] inline Footprint<kind> locate(const SampleGrid& grid, glm::vec3 p,
                                                     const CubicKernel* cubic = nullptr,
                                                     const glm::ivec3& origin = glm::ivec3(0)) {
    p = glm::clamp(p, glm::vec3(0.0f), grid.max_position);
    if constexpr (kind == FilterKind::nearest) {
        const glm::ivec3 n = glm::min(glm::ivec3(p + 0.5f), grid.dims - 1) - origin;
        return {grid.index(n.x, n.y, n.z)};
    } else if constexpr (kind == FilterKind::trilinear) {
        const glm::ivec3 lower = glm::min(glm::ivec3(p), grid.max_base);
        const glm::ivec3 base = lower - origin;
        return {grid.index(base.x, base.y, base.z), p - glm::vec3(lower)};
    } else {
        Footprint<FilterKind::cubic> footprint;
        const glm::ivec3 lower = glm::min(glm::ivec3(p), grid.max_base);
        const glm::vec3 t = p - glm::vec3(lower);
        const std::size_t strides[3] = {1, grid.row, grid.slice};
        std::array<std::size_t, 4>* offsets[3] = {&footprint.x, &footprint.y, &footprint.z};
        std::array<float, 4>* weights[3] = {&footprint.wx, &footprint.wy, &footprint.wz};
        for (int axis = 0; axis < 3; ++axis) {
            const float s = t[axis];
            const float powers[4] = {s * s * s, s * s, s, 1.0f};
            for (int n = 0; n < 4; ++n) {
                // Border voxels are replicated: indices clamp into the grid.
                const int index = std::clamp(lower[axis] - 1 + n, 0, grid.dims[axis] - 1) - origin[axis];
                (*offsets[axis])[n] = static_cast<std::size_t>(index) * strides[axis];
                float w = 0.0f;
                for (int m = 0; m < 4; ++m)
                    w += cubic->coefficients[n][m] * powers[m];
                (*weights[axis])[n] = w;
            }
        }
        return footprint;
    }
}

/// Converts a stored voxel to the arithmetic type of its channel.
template <class Out, class Stored>
inline Out load(const Stored& stored) {
    return static_cast<Out>(stored);
}

/// Four float lanes (GCC/Clang vector extension): a vec3 channel interpolated with one vector operation per step
/// instead of three scalar ones. Each lane computes what the scalar code computes, in the same order, so the
/// result is bit-identical to glm's component-wise arithmetic.
using FloatLanes = float __attribute__((vector_size(16)));

/// The fourth lane is 0. (Built from the three floats, not by a 12-byte memcpy into a vector: GCC does that through
/// the stack, and the 16-byte reload of two smaller stores stalls on store forwarding.)
[[gnu::always_inline]] inline FloatLanes load_lanes(const glm::vec3& v) {
    return FloatLanes{v.x, v.y, v.z, 0.0f};
}

using IntLanes = std::int32_t __attribute__((vector_size(16)));

/// Trilinear interpolation of 8-bit voxels whose +x neighbour is the next byte (stride_x 1), in the order of
/// reconstruct_trilinear below: each voxel pair along x is one 16-bit read, the four pairs (rows +0, +y, +z, +y+z) are
/// split into two lanes of integers and converted at once, and the four lerps along x are one vector operation.
/// uint8 converts to float exactly, so the result is bit-identical to the scalar code's.
[[gnu::always_inline]] inline float reconstruct_trilinear_bytes(const std::uint8_t* data, const SampleGrid& grid,
                                                                std::size_t b, const glm::vec3& f) {
    static_assert(std::endian::native == std::endian::little, "the pair split assumes little-endian");
    auto pair = [&](std::size_t n) {
        std::uint16_t both;
        std::memcpy(&both, data + n, sizeof both);  // voxel n in the low byte, voxel n + 1 in the high byte
        return static_cast<std::int32_t>(both);
    };
    const std::size_t sy = grid.stride_y, sz = grid.stride_z;
    const IntLanes pairs{pair(b), pair(b + sy), pair(b + sz), pair(b + sz + sy)};
    const FloatLanes lower = __builtin_convertvector(pairs & 0xff, FloatLanes);
    const FloatLanes upper = __builtin_convertvector(pairs >> 8, FloatLanes);
    const FloatLanes along_x = lower + (upper - lower) * f.x;                        // c00, c10, c01, c11
    const FloatLanes front = __builtin_shufflevector(along_x, along_x, 0, 2, 0, 2);  // c00, c01
    const FloatLanes back = __builtin_shufflevector(along_x, along_x, 1, 3, 1, 3);   // c10, c11
    const FloatLanes along_y = front + (back - front) * f.y;                         // c0, c1
    return along_y[0] + (along_y[1] - along_y[0]) * f.z;
}

/// Trilinear interpolation of a vec3 channel (the gradient), in the order of reconstruct_trilinear below.
[[gnu::always_inline]] inline glm::vec3 reconstruct_trilinear_vec3(const glm::vec3* data, const SampleGrid& grid,
                                                                   std::size_t b, const glm::vec3& f) {
    const std::size_t sx = grid.stride_x, sy = grid.stride_y, sz = grid.stride_z;
    auto lerp_x = [&](std::size_t n) {
        const FloatLanes lower = load_lanes(data[n]);
        return lower + (load_lanes(data[n + sx]) - lower) * f.x;
    };
    const FloatLanes c00 = lerp_x(b), c10 = lerp_x(b + sy), c01 = lerp_x(b + sz), c11 = lerp_x(b + sz + sy);
    const FloatLanes c0 = c00 + (c10 - c00) * f.y;
    const FloatLanes c1 = c01 + (c11 - c01) * f.y;
    const FloatLanes c = c0 + (c1 - c0) * f.z;
    return {c[0], c[1], c[2]};
}

/// Trilinear interpolation along x, then y, then z: the order every specialised version above keeps.
template <class Out, class Stored>
[[gnu::always_inline]] inline Out reconstruct_trilinear(const Stored* data, const SampleGrid& grid, std::size_t b,
                                                        const glm::vec3& f) {
    const std::size_t sx = grid.stride_x, sy = grid.stride_y, sz = grid.stride_z;
    auto v = [&](std::size_t n) { return load<Out>(data[n]); };
    const Out c00 = v(b) + (v(b + sx) - v(b)) * f.x;
    const Out c10 = v(b + sy) + (v(b + sy + sx) - v(b + sy)) * f.x;
    const Out c01 = v(b + sz) + (v(b + sz + sx) - v(b + sz)) * f.x;
    const Out c11 = v(b + sz + sy) + (v(b + sz + sy + sx) - v(b + sz + sy)) * f.x;
    const Out c0 = c00 + (c10 - c00) * f.y;
    const Out c1 = c01 + (c11 - c01) * f.y;
    return c0 + (c1 - c0) * f.z;
}

/// The channel reconstructed over a footprint: Out is float for scalars, glm::vec2/3/4 for vector channels.
template <class Out, FilterKind kind, class Stored>
[[gnu::always_inline]] inline Out reconstruct(const Stored* data, const SampleGrid& grid,
                                              const Footprint<kind>& footprint) {
    if constexpr (kind == FilterKind::nearest) {
        return load<Out>(data[footprint.index]);
    } else if constexpr (kind == FilterKind::trilinear) {
        if constexpr (std::is_same_v<Out, glm::vec3> && std::is_same_v<Stored, glm::vec3>) {
            return reconstruct_trilinear_vec3(data, grid, footprint.base, footprint.fraction);
        } else {
            if constexpr (std::is_same_v<Out, float> && std::is_same_v<Stored, std::uint8_t>)
                if (grid.stride_x == 1)
                    return reconstruct_trilinear_bytes(data, grid, footprint.base, footprint.fraction);
            return reconstruct_trilinear<Out>(data, grid, footprint.base, footprint.fraction);
        }
    } else {
        Out sum(0.0f);
        for (int k = 0; k < 4; ++k) {
            Out plane(0.0f);
            for (int j = 0; j < 4; ++j) {
                const Stored* row = data + footprint.z[k] + footprint.y[j];
                Out line = load<Out>(row[footprint.x[0]]) * footprint.wx[0];
                for (int i = 1; i < 4; ++i)
                    line += load<Out>(row[footprint.x[i]]) * footprint.wx[i];
                plane += line * footprint.wy[j];
            }
            sum += plane * footprint.wz[k];
        }
        return sum;
    }
}

}  // namespace volren::cpu
