#pragma once
// The clock every stage timing (RenderStats, `volren render --stats`, the viewer) is read from.

#include <chrono>

namespace volren {

using Clock = std::chrono::steady_clock;

/// Seconds from start to now.
inline double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace volren
