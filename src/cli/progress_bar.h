#pragma once
// A progress bar on stderr, shown only when stderr is a terminal and the work has taken over a second.

#include <chrono>
#include <mutex>

namespace volren::cli {

class ProgressBar {
public:
    explicit ProgressBar(bool enabled);
    ~ProgressBar();
    /// Thread-safe; cheap when called often (redraws at most every 100 ms).
    void update(double fraction_done);

private:
    bool enabled_;
    bool drawn_ = false;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_draw_;
    std::mutex mutex_;
};

}  // namespace volren::cli
