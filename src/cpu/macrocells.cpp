#include "macrocells.h"

#include <glm/vector_relational.hpp>

#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace volren::cpu {

void MacrocellGrid::classify(const std::function<bool(const CellRange&)>& is_empty) {
    // Chebyshev distance map over the empty cells: r = 1 + the smallest radius among the 26 neighbours, iterated
    // to its fixed point (cells beyond the grid count as arbitrarily empty: rays end at the volume's bounds).
    constexpr int max_radius = 255;
    for (std::size_t n = 0; n < ranges_.size(); ++n)
        cells_[n] = is_empty(ranges_[n]) ? max_radius : 0;
    bool changed = true;
    while (changed) {
        changed = false;
        for (int c = 0; c < cell_dims_.z; ++c)
            for (int b = 0; b < cell_dims_.y; ++b)
                for (int a = 0; a < cell_dims_.x; ++a) {
                    std::uint8_t& radius = cells_[index(a, b, c)];
                    if (radius == 0) continue;
                    int smallest = max_radius - 1;
                    for (int dc = -1; dc <= 1; ++dc)
                        for (int db = -1; db <= 1; ++db)
                            for (int da = -1; da <= 1; ++da) {
                                const glm::ivec3 neighbour(a + da, b + db, c + dc);
                                if (glm::any(glm::lessThan(neighbour, glm::ivec3(0))) ||
                                    glm::any(glm::greaterThanEqual(neighbour, cell_dims_)))
                                    continue;
                                smallest =
                                    std::min(smallest, int(cells_[index(neighbour.x, neighbour.y, neighbour.z)]));
                            }
                    const auto updated = static_cast<std::uint8_t>(smallest + 1);
                    if (updated < radius) {
                        radius = updated;
                        changed = true;
                    }
                }
    }
}

}  // namespace volren::cpu
