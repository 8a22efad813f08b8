#pragma once
// The CPU raycaster behind the viewer, on a worker thread: progressive refinement (Jonsson 2005, section 5.5.5:
// reduce the resolution while the user works, then increase it step by step). Each request is rendered first at a
// coarse resolution picked so that it takes about a frame, then at successively finer ones up to full resolution;
// while the user drags, only the coarse level is rendered. A new request abandons the frame in progress through
// RenderOptions::cancel, so the UI thread never waits for the raycaster.

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <volren/core/camera.h>
#include <volren/core/image.h>
#include <volren/cpu/raycaster.h>
#include <volren/core/scene.h>

namespace volren::viewer {

struct ProgressiveFrame {
    Image image;
    int divisor = 1;       ///< the image is the full size divided by this (1: full quality)
    double seconds = 0.0;  ///< render time of this level
    double setup_seconds = 0.0;
    std::uint64_t generation = 0;  ///< the request it answers
};

class ProgressiveRenderer {
public:
    /// threads: the raycaster's worker threads (0: all cores).
    explicit ProgressiveRenderer(int threads = 0);
    ~ProgressiveRenderer();
    ProgressiveRenderer(const ProgressiveRenderer&) = delete;
    ProgressiveRenderer& operator=(const ProgressiveRenderer&) = delete;

    /// A new scene (volume loaded): the raycaster is rebuilt on the worker for the next request.
    void set_scene(std::shared_ptr<const Scene> scene);
    /// The scene of the last set_scene with new transfer functions (of the same kind) and nothing else changed:
    /// the raycaster takes them on the worker without preparing the volume again.
    void set_transfer_functions(std::shared_ptr<const Scene> scene);
    /// Asks for the view; interacting renders the coarse level only. A request equal to the last one is ignored.
    /// Returns the generation that answers it (ProgressiveFrame::generation).
    std::uint64_t request(const Camera& camera, const ImageSettings& settings, bool interacting);
    /// The newest finished frame not yet taken, if any.
    std::optional<ProgressiveFrame> take_frame();
    /// True once the full-quality frame of the latest request (not interacting) has been produced (taken or not).
    bool finished() const;
    /// The error of the last raycaster set-up or render (a scene this renderer cannot honour), cleared by set_scene.
    std::optional<std::string> error() const;

private:
    struct Request {
        std::shared_ptr<const Scene> scene;
        Camera camera;
        ImageSettings settings;
        bool interacting = false;
        std::uint64_t generation = 0;
        std::uint64_t scene_revision = 0;
        std::uint64_t rebuild_revision = 0;  ///< the last revision that needs a new raycaster
    };
    void run();
    bool superseded(std::uint64_t generation) const;

    int threads_;
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    Request pending_;
    std::uint64_t scene_revision_ = 0;
    std::uint64_t rebuild_revision_ = 0;
    bool has_request_ = false;
    bool stop_ = false;
    std::atomic<bool> cancel_{false};
    std::optional<ProgressiveFrame> ready_;
    std::uint64_t finished_generation_ = 0;
    std::optional<std::string> error_;
    double full_frame_seconds_ = 0.0;  ///< the last full-quality frame's time, to pick the coarse level
    std::thread worker_;
};

}  // namespace volren::viewer
