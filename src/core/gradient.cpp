#include <volren/core/gradient.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "parallel.h"

namespace volren {

std::string_view to_string(GradientOperator op) {
    switch (op) {
    case GradientOperator::central: return "central";
    case GradientOperator::sobel: return "sobel";
    case GradientOperator::zucker_hummel: return "zucker_hummel";
    }
    return "unknown";
}

std::optional<GradientOperator> parse_gradient_operator(std::string_view name) {
    constexpr GradientOperator all[] = {GradientOperator::central, GradientOperator::sobel,
                                        GradientOperator::zucker_hummel};
    for (GradientOperator op : all)
        if (name == to_string(op)) return op;
    return std::nullopt;
}

namespace {

// Values as float in one array, so the stencils below read a single type.
std::vector<float> values_as_float(const Volume& volume) {
    std::vector<float> values(volume.voxel_count());
    auto convert = [&](auto typed) { std::copy(typed.begin(), typed.end(), values.begin()); };
    switch (volume.type()) {
    case ScalarType::uint8: convert(volume.data<std::uint8_t>()); break;
    case ScalarType::uint16: convert(volume.data<std::uint16_t>()); break;
    case ScalarType::int16: convert(volume.data<std::int16_t>()); break;
    case ScalarType::float32: convert(volume.data<float>()); break;
    }
    return values;
}

// The values of a box of voxels (as float, x fastest) within a volume of `dims`: the whole volume, or a brick and
// its ghosts. Indices are the volume's; the stencils clamp them into the volume, and the box must hold every voxel
// they then read.
struct Grid {
    const float* values;
    glm::ivec3 first;  // the volume index of the box's voxel 0
    glm::ivec3 size;
    glm::ivec3 dims;
    // The box's row (y, z), indexed by x - first.x.
    const float* row(int y, int z) const {
        return values + static_cast<std::size_t>(size.x) *
                            (static_cast<std::size_t>(y - first.y) + static_cast<std::size_t>(size.y) * (z - first.z));
    }
};

// Neighbour indices along one axis, clamped at the border; the distance between them (in voxels) is what the
// difference is divided by, so the border gets a one-sided difference and a 1-voxel axis gets 0.
struct AxisStencil {
    int minus, plus;
    double distance;
};
AxisStencil stencil(int n, int size) {
    const int minus = std::max(n - 1, 0);
    const int plus = std::min(n + 1, size - 1);
    return {minus, plus, static_cast<double>(plus - minus)};
}

// Weights of the 3x3 neighbour pairs across the axis, indexed [d1 + 1][d2 + 1] by the offsets across it.
using CrossWeights = std::array<std::array<double, 3>, 3>;

// A central difference along each axis, averaged over the 3x3 neighbour pairs across it with the given weights
// and divided by their total, so that a linear field gives its exact slope; border voxels replicated. Done a row
// (fixed j, k) at a time: the 3x3 neighbour rows and the divisors are found once per row, and each voxel then
// costs 27 differences (per voxel, the index arithmetic cost ten times the arithmetic).
void weighted_difference_row(const Grid& grid, int j, int k, const glm::dvec3& spacing, const CrossWeights& weight,
                             int i_begin, int i_end, glm::vec3* out) {
    const glm::ivec3 dims = grid.dims;
    double total_weight = 0.0;
    for (const auto& row : weight)
        for (double w : row)
            total_weight += w;
    auto row_at = [&](int y, int z) { return grid.row(std::clamp(y, 0, dims.y - 1), std::clamp(z, 0, dims.z - 1)); };
    const int x0 = grid.first.x;
    const AxisStencil sy = stencil(j, dims.y), sz = stencil(k, dims.z);
    // rows[dy + 1][dz + 1]: the row at (j + dy, k + dz) for the x difference; y_plus/y_minus[dz + 1] and
    // z_plus/z_minus[dy + 1]: the rows the y and z differences take across their axes.
    const float* rows[3][3];
    const float *y_plus[3], *y_minus[3], *z_plus[3], *z_minus[3];
    for (int d = -1; d <= 1; ++d) {
        for (int e = -1; e <= 1; ++e)
            rows[d + 1][e + 1] = row_at(j + d, k + e);
        y_plus[d + 1] = row_at(sy.plus, k + d);
        y_minus[d + 1] = row_at(sy.minus, k + d);
        z_plus[d + 1] = row_at(j + d, sz.plus);
        z_minus[d + 1] = row_at(j + d, sz.minus);
    }
    const double y_scale = sy.distance > 0 ? 1.0 / (total_weight * sy.distance * spacing.y) : 0.0;
    const double z_scale = sz.distance > 0 ? 1.0 / (total_weight * sz.distance * spacing.z) : 0.0;
    for (int i = i_begin; i < i_end; ++i) {
        const AxisStencil sx = stencil(i, dims.x);
        const int plus = sx.plus - x0, minus = sx.minus - x0;
        const int column[3] = {minus, i - x0, plus};  // i - 1, i, i + 1 clamped: the x offsets across y and z
        double gx = 0.0, gy = 0.0, gz = 0.0;
        // The weight index order follows the axes: across x it is [dy][dz], across y [dz][dx], across z [dx][dy].
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) {
                gx += weight[a][b] * (rows[a][b][plus] - double(rows[a][b][minus]));
                gy += weight[a][b] * (y_plus[a][column[b]] - double(y_minus[a][column[b]]));
                gz += weight[a][b] * (z_plus[b][column[a]] - double(z_minus[b][column[a]]));
            }
        const double x_scale = sx.distance > 0 ? 1.0 / (total_weight * sx.distance * spacing.x) : 0.0;
        out[i - i_begin] = glm::vec3(static_cast<float>(x_scale > 0 ? gx * x_scale : 0.0),
                                     static_cast<float>(y_scale > 0 ? gy * y_scale : 0.0),
                                     static_cast<float>(z_scale > 0 ? gz * z_scale : 0.0));
    }
}

// The 3x3x3 Sobel operator: [1,2,1] x [1,2,1] across the axis (total weight 16).
constexpr CrossWeights sobel_weights{{{1.0, 2.0, 1.0}, {2.0, 4.0, 2.0}, {1.0, 2.0, 1.0}}};

// The 3x3x3 Zucker-Hummel operator (Zucker & Hummel 1981): each neighbour pair weighted by the inverse of its
// distance from the axis, 1 (face), 1/sqrt(2) (edge), 1/sqrt(3) (corner), i.e. the x derivative weights the
// voxels (+-1, dy, dz) by 1 / sqrt(1 + dy^2 + dz^2); total weight 1 + 4/sqrt(2) + 4/sqrt(3).
const double edge_weight = 1.0 / std::sqrt(2.0), corner_weight = 1.0 / std::sqrt(3.0);
const CrossWeights zucker_hummel_weights{{{corner_weight, edge_weight, corner_weight},
                                          {edge_weight, 1.0, edge_weight},
                                          {corner_weight, edge_weight, corner_weight}}};

// Central differences over one row (fixed j, k): the same arithmetic as central_difference, with the row's
// neighbour rows and divisors found once instead of per voxel.
void central_difference_row(const Grid& grid, int j, int k, const glm::dvec3& spacing, int i_begin, int i_end,
                            glm::vec3* out) {
    const glm::ivec3 dims = grid.dims;
    const AxisStencil sy = stencil(j, dims.y), sz = stencil(k, dims.z);
    auto row_at = [&](int y, int z) { return grid.row(y, z); };
    const int x0 = grid.first.x;
    const float* row = row_at(j, k);
    const float* y_plus = row_at(sy.plus, k);
    const float* y_minus = row_at(sy.minus, k);
    const float* z_plus = row_at(j, sz.plus);
    const float* z_minus = row_at(j, sz.minus);
    const double y_scale = sy.distance > 0 ? 1.0 / (sy.distance * spacing.y) : 0.0;
    const double z_scale = sz.distance > 0 ? 1.0 / (sz.distance * spacing.z) : 0.0;
    const double x_inner = 1.0 / (2.0 * spacing.x), x_border = 1.0 / spacing.x;
    for (int i = i_begin; i < i_end; ++i) {
        const int minus = std::max(i - 1, 0), plus = std::min(i + 1, dims.x - 1);
        const double x_scale = plus - minus == 2 ? x_inner : (plus > minus ? x_border : 0.0);
        const int n = i - x0;
        out[i - i_begin] = glm::vec3(glm::dvec3((row[plus - x0] - double(row[minus - x0])) * x_scale,
                                                (y_plus[n] - double(y_minus[n])) * y_scale,
                                                (z_plus[n] - double(z_minus[n])) * z_scale));
    }
}

}  // namespace

namespace {

// Gradients of one row (j, k) of voxels [i_begin, i_end), non-finite ones set to zero.
void gradient_row(const Grid& grid, int j, int k, const glm::dvec3& spacing, GradientOperator op, int i_begin,
                  int i_end, glm::vec3* row) {
    switch (op) {
    case GradientOperator::central: central_difference_row(grid, j, k, spacing, i_begin, i_end, row); break;
    case GradientOperator::sobel:
        weighted_difference_row(grid, j, k, spacing, sobel_weights, i_begin, i_end, row);
        break;
    case GradientOperator::zucker_hummel:
        weighted_difference_row(grid, j, k, spacing, zucker_hummel_weights, i_begin, i_end, row);
        break;
    }
    // A stencil touching NaN/Inf gives a non-finite difference: such a voxel has no usable gradient, and zero
    // keeps shading finite.
    for (int i = 0; i < i_end - i_begin; ++i)
        if (!std::isfinite(row[i].x) || !std::isfinite(row[i].y) || !std::isfinite(row[i].z)) row[i] = glm::vec3(0.0f);
}

}  // namespace

std::vector<glm::vec3> compute_gradients(const Volume& volume, GradientOperator op) {
    const std::vector<float> values = values_as_float(volume);
    const glm::ivec3 dims = volume.dims();
    const Grid grid{values.data(), glm::ivec3(0), dims, dims};
    const glm::dvec3 spacing = volume.spacing();
    std::vector<glm::vec3> gradients(volume.voxel_count());
    detail::parallel_for(0, dims.z, 1, [&](int first_slice, int end_slice) {
        for (int k = first_slice; k != end_slice; ++k)
            for (int j = 0; j < dims.y; ++j)
                gradient_row(grid, j, k, spacing, op, 0, dims.x, &gradients[volume.index(0, j, k)]);
    });
    return gradients;
}

void compute_gradient_box(const float* box_values, glm::ivec3 box_first, glm::ivec3 box_size, glm::ivec3 dims,
                          glm::dvec3 spacing, GradientOperator op, glm::ivec3 first, glm::ivec3 count, glm::vec3* out) {
    const Grid grid{box_values, box_first, box_size, dims};
    for (int k = 0; k < count.z; ++k)
        for (int j = 0; j < count.y; ++j)
            gradient_row(grid, first.y + j, first.z + k, spacing, op, first.x, first.x + count.x,
                         out + static_cast<std::size_t>(count.x) *
                                   (static_cast<std::size_t>(j) + static_cast<std::size_t>(count.y) * k));
}

}  // namespace volren
