#include "macrocells.h"

#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace volren::cpu {

MacrocellGrid::MacrocellGrid(const SampleGrid& grid, const std::function<float(std::size_t)>& value,
                             const std::function<float(std::size_t)>& gradient_magnitude, int filter_behind,
                             int filter_reach)
    : cell_dims_((grid.dims + cell_size - 1) / cell_size), max_position_(grid.max_position) {
    ranges_.resize(static_cast<std::size_t>(cell_dims_.x) * cell_dims_.y * cell_dims_.z);
    cells_.assign(ranges_.size(), 0);
    // One voxel of margin beyond what the filter reads, on each side.
    const int behind = filter_behind + 1, reach = filter_reach + 1;
    tbb::parallel_for(tbb::blocked_range<int>(0, cell_dims_.z), [&](const tbb::blocked_range<int>& slabs) {
        for (int c = slabs.begin(); c != slabs.end(); ++c)
            for (int b = 0; b < cell_dims_.y; ++b)
                for (int a = 0; a < cell_dims_.x; ++a) {
                    const glm::ivec3 cell(a, b, c);
                    const glm::ivec3 lo = glm::max(cell * cell_size - behind, glm::ivec3(0));
                    const glm::ivec3 hi = glm::min(cell * cell_size + (cell_size - 1) + reach, grid.dims - 1);
                    CellRange range{std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                                    0.0f};
                    for (int k = lo.z; k <= hi.z; ++k)
                        for (int j = lo.y; j <= hi.y; ++j)
                            for (int i = lo.x; i <= hi.x; ++i) {
                                const std::size_t n = grid.index(i, j, k);
                                const float v = value(n);
                                if (std::isfinite(v)) {
                                    range.value_min = std::min(range.value_min, v);
                                    range.value_max = std::max(range.value_max, v);
                                }
                                if (gradient_magnitude) range.gradient_max = std::max(range.gradient_max,
                                                                                      gradient_magnitude(n));
                            }
                    if (!(range.value_min <= range.value_max)) range.value_min = range.value_max = 0.0f;
                    ranges_[index(a, b, c)] = range;
                }
    });
}

void MacrocellGrid::classify(const std::function<bool(const CellRange&)>& is_empty) {
    for (std::size_t n = 0; n < ranges_.size(); ++n) cells_[n] = is_empty(ranges_[n]) ? 1 : 0;
}

} // namespace volren::cpu
