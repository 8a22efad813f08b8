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
#include <algorithm>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "parallel.h"

#include <volren/core/bricked_volume.h>
#include <volren/core/ray.h>
#include <volren/core/ray_sampling.h>

#include "reconstruction.h"

namespace volren::cpu {

struct CellRange {
    float value_min;
    float value_max;
    float gradient_max;  ///< largest gradient magnitude in the support (0 when gradients are not tracked)
};

class MacrocellGrid {
public:
    static constexpr int cell_size = macrocell_size;  // ray_sampling.h: the same on every renderer

    MacrocellGrid() = default;
    /// value(n) gives voxel n's scalar, gradient_magnitude(n) its gradient magnitude. filter_reach is how many
    /// voxels beyond the lower corner a filter reads (1 for nearest/trilinear, 2 for cubic), filter_behind how
    /// many before it (0, or 1 for cubic).
    /// Value and GradientMagnitude are callables float(std::size_t); track_gradient false ignores the latter.
    template <class Value, class GradientMagnitude>
    MacrocellGrid(const SampleGrid& grid, const Value& value, const GradientMagnitude& gradient_magnitude,
                  bool track_gradient, int filter_behind, int filter_reach);

    /// The cells of a bricked volume, whose value ranges it measured when it was opened over the same support
    /// (BrickedVolume::macrocell_ranges); gradients are not tracked.
    MacrocellGrid(const SampleGrid& grid, const BrickedVolume& bricks)
        : cell_dims_(bricks.macrocell_counts()), max_position_(grid.max_position) {
        ranges_.reserve(bricks.macrocell_ranges().size());
        for (const BrickRange& range : bricks.macrocell_ranges())
            ranges_.push_back({range.min, range.max, 0.0f});
        cells_.assign(ranges_.size(), 0);
    }

    /// Marks each cell empty or not with predicate(range); cheap (one call per cell).
    void classify(const std::function<bool(const CellRange&)>& is_empty);

    bool empty() const { return cells_.empty(); }
    glm::ivec3 cell_dims() const { return cell_dims_; }
    std::size_t bytes() const { return ranges_.size() * sizeof(CellRange) + cells_.size(); }
    const CellRange& range(int a, int b, int c) const { return ranges_[index(a, b, c)]; }

    /// The cell holding index-space position p (clamped into the grid).
    glm::ivec3 cell_of(const glm::vec3& p) const {
        return glm::min(glm::ivec3(glm::clamp(p, glm::vec3(0.0f), max_position_)) / cell_size, cell_dims_ - 1);
    }
    /// 0 when the cell is not empty; otherwise r >= 1 such that every cell within Chebyshev distance r - 1 of it
    /// is empty too (a distance map over the empty cells), so a ray can leap the whole (2r - 1)^3 block at once.
    int empty_radius(const glm::ivec3& cell) const { return cells_[index(cell.x, cell.y, cell.z)]; }
    bool is_empty(const glm::ivec3& cell) const { return empty_radius(cell) != 0; }

private:
    std::size_t index(int a, int b, int c) const {
        return static_cast<std::size_t>(a) +
               static_cast<std::size_t>(cell_dims_.x) *
                   (static_cast<std::size_t>(b) + static_cast<std::size_t>(cell_dims_.y) * c);
    }
    glm::ivec3 cell_dims_{0};
    glm::vec3 max_position_{0.0f};
    std::vector<CellRange> ranges_;
    std::vector<std::uint8_t> cells_;  ///< empty radius under the current transfer function (0 = not empty)
};

template <class Value, class GradientMagnitude>
MacrocellGrid::MacrocellGrid(const SampleGrid& grid, const Value& value, const GradientMagnitude& gradient_magnitude,
                             bool track_gradient, int filter_behind, int filter_reach)
    : cell_dims_((grid.dims + cell_size - 1) / cell_size), max_position_(grid.max_position) {
    ranges_.resize(static_cast<std::size_t>(cell_dims_.x) * cell_dims_.y * cell_dims_.z);
    cells_.assign(ranges_.size(), 0);
    // One voxel of margin beyond what the filter reads, on each side.
    const int behind = filter_behind + 1, reach = filter_reach + 1;
    detail::parallel_for(0, cell_dims_.z, 1, [&](int first_slab, int end_slab) {
        for (int c = first_slab; c != end_slab; ++c)
            for (int b = 0; b < cell_dims_.y; ++b)
                for (int a = 0; a < cell_dims_.x; ++a) {
                    const glm::ivec3 cell(a, b, c);
                    const glm::ivec3 lo = glm::max(cell * cell_size - behind, glm::ivec3(0));
                    const glm::ivec3 hi = glm::min(cell * cell_size + (cell_size - 1) + reach, grid.dims - 1);
                    float value_min = std::numeric_limits<float>::infinity();
                    float value_max = -std::numeric_limits<float>::infinity();
                    float gradient_max = 0.0f;
                    for (int k = lo.z; k <= hi.z; ++k)
                        for (int j = lo.y; j <= hi.y; ++j) {
                            const std::size_t row = grid.index(0, j, k);
                            for (int i = lo.x; i <= hi.x; ++i) {
                                const float v = value(row + static_cast<std::size_t>(i));
                                // NaN/Inf voxels are ignored: a sample touching them is transparent anyway.
                                if (std::isfinite(v)) {
                                    value_min = std::min(value_min, v);
                                    value_max = std::max(value_max, v);
                                }
                                if (track_gradient)
                                    gradient_max =
                                        std::max(gradient_max, gradient_magnitude(row + static_cast<std::size_t>(i)));
                            }
                        }
                    if (!(value_min <= value_max)) value_min = value_max = 0.0f;
                    ranges_[index(a, b, c)] = CellRange{value_min, value_max, gradient_max};
                }
    });
}

}  // namespace volren::cpu
