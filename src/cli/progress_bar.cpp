#include "progress_bar.h"

#include <cstdio>
#include <unistd.h>

namespace volren::cli {

ProgressBar::ProgressBar(bool enabled)
    : enabled_(enabled && isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

ProgressBar::~ProgressBar() {
    if (drawn_) std::fputs("\r\033[K", stderr);
}

void ProgressBar::update(double fraction_done) {
    if (!enabled_) return;
    // Tiles finish on worker threads; a busy bar is never worth waiting for, so skip when another thread draws.
    std::unique_lock lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - start_ < std::chrono::seconds(1) || now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    constexpr int width = 40;
    const int filled = static_cast<int>(fraction_done * width + 0.5);
    char bar[width + 1];
    for (int n = 0; n < width; ++n)
        bar[n] = n < filled ? '#' : '.';
    bar[width] = '\0';
    std::fprintf(stderr, "\rrendering [%s] %3d%%", bar, static_cast<int>(fraction_done * 100.0 + 0.5));
    std::fflush(stderr);
    drawn_ = true;
}

}  // namespace volren::cli
