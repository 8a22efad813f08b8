#include "progressive_renderer.h"

#include <chrono>
#include <vector>

#include <volren/core/error.h>

namespace volren::viewer {

namespace {
// A coarse level should take about one UI frame: the coarsest divisor whose predicted time (full-frame time over
// divisor^2, rays scaling with pixels) is under this.
constexpr double interactive_seconds = 1.0 / 30.0;
constexpr int max_divisor = 8;
}  // namespace

ProgressiveRenderer::ProgressiveRenderer(int threads) : threads_(threads), worker_([this] { run(); }) {}

ProgressiveRenderer::~ProgressiveRenderer() {
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
        cancel_ = true;
    }
    wake_.notify_all();
    worker_.join();
}

void ProgressiveRenderer::set_scene(std::shared_ptr<const Scene> scene) {
    std::lock_guard lock(mutex_);
    pending_.scene = std::move(scene);
    ++scene_revision_;
    rebuild_revision_ = scene_revision_;
    error_.reset();
    ready_.reset();  // a frame of the previous scene, not yet taken, must not be shown as this one's
    full_frame_seconds_ = 0.0;
    // The next request carries the scene; a frame in progress with the old one is worthless.
    cancel_ = true;
}

void ProgressiveRenderer::set_transfer_functions(std::shared_ptr<const Scene> scene) {
    std::lock_guard lock(mutex_);
    pending_.scene = std::move(scene);
    ++scene_revision_;  // rebuild_revision_ stays: the raycaster of the last rebuild takes the new functions
    error_.reset();
    ready_.reset();
    cancel_ = true;
}

std::uint64_t ProgressiveRenderer::request(const Camera& camera, const ImageSettings& settings, bool interacting) {
    std::uint64_t generation = 0;
    {
        std::lock_guard lock(mutex_);
        const bool same = has_request_ && pending_.scene_revision == scene_revision_ && pending_.camera == camera &&
                          pending_.settings.width == settings.width && pending_.settings.height == settings.height &&
                          pending_.settings.background == settings.background && pending_.interacting == interacting;
        if (same) return pending_.generation;
        pending_.camera = camera;
        pending_.settings = settings;
        pending_.interacting = interacting;
        pending_.scene_revision = scene_revision_;
        pending_.rebuild_revision = rebuild_revision_;
        ++pending_.generation;
        has_request_ = true;
        cancel_ = true;
        generation = pending_.generation;
    }
    wake_.notify_all();
    return generation;
}

std::optional<ProgressiveFrame> ProgressiveRenderer::take_frame() {
    std::lock_guard lock(mutex_);
    std::optional<ProgressiveFrame> frame = std::move(ready_);
    ready_.reset();
    return frame;
}

bool ProgressiveRenderer::finished() const {
    std::lock_guard lock(mutex_);
    return has_request_ && !pending_.interacting && finished_generation_ == pending_.generation;
}

std::optional<std::string> ProgressiveRenderer::error() const {
    std::lock_guard lock(mutex_);
    return error_;
}

bool ProgressiveRenderer::superseded(std::uint64_t generation) const {
    std::lock_guard lock(mutex_);
    return stop_ || pending_.generation != generation;
}

void ProgressiveRenderer::run() {
    std::unique_ptr<CpuRaycaster> raycaster;
    std::uint64_t built_revision = 0;
    std::uint64_t done_generation = 0;
    while (true) {
        Request request;
        double full_seconds = 0.0;
        {
            std::unique_lock lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || (has_request_ && pending_.generation != done_generation); });
            if (stop_) return;
            request = pending_;
            full_seconds = full_frame_seconds_;
            cancel_ = false;
        }
        done_generation = request.generation;
        const auto fail = [&](const std::string& message) {
            std::lock_guard lock(mutex_);
            error_ = message;
            finished_generation_ = request.generation;  // nothing more will come of this request
        };
        if (!request.scene) continue;
        if (!raycaster || built_revision != request.scene_revision) {
            // Set-up (gradients, tables) is not cancellable; it runs once per scene change, and an edit of the
            // transfer functions alone rebuilds the tables only (Renderer::set_transfer_functions).
            try {
                if (raycaster && built_revision >= request.rebuild_revision)
                    raycaster->set_transfer_functions(request.scene->transfer_function,
                                                      request.scene->transfer_function_2d,
                                                      request.scene->gradient_opacity);
                else raycaster = std::make_unique<CpuRaycaster>(*request.scene);
                built_revision = request.scene_revision;
            } catch (const Error& e) {
                raycaster.reset();
                fail(e.what());
                continue;
            }
        }

        // The levels: the coarse one (unless the full frame is already fast), then halving up to full quality.
        int coarse = 1;
        if (full_seconds <= 0.0) coarse = 4;  // nothing measured yet for this scene
        while (coarse < max_divisor && full_seconds / (coarse * coarse) > interactive_seconds)
            coarse *= 2;
        std::vector<int> divisors;
        for (int d = coarse; d >= 1; d /= 2) {
            divisors.push_back(d);
            if (request.interacting) break;
        }
        for (int divisor : divisors) {
            if (superseded(request.generation)) break;
            ImageSettings settings = request.settings;
            settings.width = std::max(1, settings.width / divisor);
            settings.height = std::max(1, settings.height / divisor);
            RenderOptions options;
            options.threads = threads_;
            options.cancel = &cancel_;
            RenderStats stats;
            ProgressiveFrame frame;
            try {
                frame.image = raycaster->render(request.camera, settings, options, &stats);
            } catch (const Error& e) {
                fail(e.what());
                break;
            }
            std::lock_guard lock(mutex_);
            if (stop_ || pending_.generation != request.generation || cancel_) break;  // abandoned mid-frame
            frame.divisor = divisor;
            frame.seconds = stats.seconds;
            frame.setup_seconds = stats.setup_seconds;
            frame.generation = request.generation;
            if (divisor == 1) {
                full_frame_seconds_ = stats.seconds;
                if (!request.interacting) finished_generation_ = request.generation;
            } else if (full_frame_seconds_ <= 0.0) {
                full_frame_seconds_ = stats.seconds * divisor * divisor;  // an estimate until a full frame is timed
            }
            ready_ = std::move(frame);
        }
    }
}

}  // namespace volren::viewer
