#include "macrocells.h"

#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace volren::cpu {

void MacrocellGrid::classify(const std::function<bool(const CellRange&)>& is_empty) {
    for (std::size_t n = 0; n < ranges_.size(); ++n) cells_[n] = is_empty(ranges_[n]) ? 1 : 0;
}

} // namespace volren::cpu
