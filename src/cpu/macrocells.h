#pragma once
// Internal: the min-max macrocell grid behind empty-space skipping (Levoy 1990's hierarchical skipping, one level).
//
// Cell (a, b, c) covers index-space positions [8a, 8a + 8) x ... and records the range of every voxel a
// reconstruction filter can read from a sample inside it (widened by one voxel more on every side, so that
// float rounding of a sample position can never read outside what was recorded). A transfer function then marks
// a cell empty when it gives zero opacity over the whole recorded range; a ray may pass over empty cells without
// sampling them, which leaves the image bit-identical.

#include <cmath>
#include <cstdint>
#include <limits>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include <volren/ray.h>

#include "reconstruction.h"

namespace volren::cpu {

struct CellRange {
    float value_min;
    float value_max;
    float gradient_max;  ///< largest gradient magnitude in the support (0 when gradients are not tracked)
};

class MacrocellGrid {
public:
    static constexpr int cell_size = 8;

    MacrocellGrid() = default;
    /// value(n) gives voxel n's scalar (NaN/Inf voxels are ignored: a sample touching them is transparent anyway);
    /// gradient_magnitude may be empty. filter_reach is how many voxels beyond the lower corner a filter reads
    /// (1 for nearest/trilinear, 2 for cubic), filter_behind how many before it (0, or 1 for cubic).
    MacrocellGrid(const SampleGrid& grid, const std::function<float(std::size_t)>& value,
                  const std::function<float(std::size_t)>& gradient_magnitude, int filter_behind, int filter_reach);

    /// Marks each cell empty or not with predicate(range); cheap (one call per cell).
    void classify(const std::function<bool(const CellRange&)>& is_empty);

    bool empty() const { return cells_.empty(); }
    glm::ivec3 cell_dims() const { return cell_dims_; }
    const CellRange& range(int a, int b, int c) const { return ranges_[index(a, b, c)]; }

    /// The cell holding index-space position p (clamped into the grid).
    glm::ivec3 cell_of(const glm::vec3& p) const {
        return glm::min(glm::ivec3(glm::clamp(p, glm::vec3(0.0f), max_position_)) / cell_size, cell_dims_ - 1);
    }
    bool is_empty(const glm::ivec3& cell) const { return cells_[index(cell.x, cell.y, cell.z)] != 0; }

    /// The parameter t at which a ray leaves the cell's box [8a, 8a+8) x ...: origin and inverse_direction are
    /// the index-space ray's (inverse_direction components are +-inf for zero direction components).
    double exit_t(const glm::ivec3& cell, const glm::dvec3& origin, const glm::dvec3& inverse_direction) const {
        double t_exit = std::numeric_limits<double>::infinity();
        for (int axis = 0; axis < 3; ++axis) {
            const double inverse = inverse_direction[axis];
            if (std::isinf(inverse)) continue;
            const double boundary = (cell[axis] + (inverse > 0.0 ? 1 : 0)) * double(cell_size);
            t_exit = std::min(t_exit, (boundary - origin[axis]) * inverse);
        }
        return t_exit;
    }

private:
    std::size_t index(int a, int b, int c) const {
        return static_cast<std::size_t>(a) +
               static_cast<std::size_t>(cell_dims_.x) * (static_cast<std::size_t>(b) +
                                                         static_cast<std::size_t>(cell_dims_.y) * c);
    }
    glm::ivec3 cell_dims_{0};
    glm::vec3 max_position_{0.0f};
    std::vector<CellRange> ranges_;
    std::vector<std::uint8_t> cells_;  ///< 1 = empty under the current transfer function
};

} // namespace volren::cpu
