#pragma once
// The CPU raycaster: one ray per pixel, front-to-back emission-absorption compositing.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <volren/core/camera.h>
#include <volren/core/image.h>
#include <volren/core/render_plan.h>
#include <volren/core/scene.h>

namespace volren {

struct RenderOptions {
    /// Worker threads; 0 means all cores. The image is bit-identical for any count.
    int threads = 0;
    /// Called with the fraction of tiles done, from worker threads (serialised by the caller's own means).
    std::function<void(double fraction_done)> progress;
    /// When non-null: checked before each tile; once it reads true the remaining tiles are skipped and render()
    /// returns early with those tiles left at (0,0,0,0). The caller owns the flag and knows it abandoned the frame
    /// (the viewer's progressive refinement drops a frame in progress this way when the view changes).
    const std::atomic<bool>* cancel = nullptr;
};

/// Where a raycaster's one-time set-up went, in seconds.
struct SetupBreakdown {
    double gradients = 0.0;          ///< gradient operator over the volume (shading, gradient-magnitude functions)
    double tables = 0.0;             ///< classification, 2D and pre-integration tables
    double preclassification = 0.0;  ///< pre / pre_grey without shading (shaded ones classify per frame)
    double macrocells = 0.0;         ///< empty-space skipping's min-max grid and its classification
};

/// A stage of the render plan that ran, as measured.
struct StageMeasurement {
    std::string name;  ///< as in the plan (PlannedStage::name)
    double seconds = 0.0;
    std::uint64_t bytes = 0;  ///< memory the stage's result holds
    bool per_frame = false;
};

struct RenderStats {
    double seconds = 0.0;           ///< the frame, excluding set-up (per-frame pre-classification included)
    double setup_seconds = 0.0;     ///< once per raycaster: the sum of setup below and conversions
    SetupBreakdown setup;
    double classify_seconds = 0.0;  ///< per frame: pre-classification that depends on the view (headlight), else 0
    std::uint64_t rays = 0;         ///< rays that entered the volume
    std::uint64_t samples = 0;      ///< samples (or, pre-integrated, segments) classified
    std::uint64_t samples_skipped = 0;        ///< lattice samples passed over by empty-space skipping
    std::uint64_t rays_terminated_early = 0;  ///< rays stopped by the early-termination threshold
    int threads = 0;
    /// Every stage of the plan that ran: the raycaster's set-up ones, then this frame's (per_frame), in order.
    std::vector<StageMeasurement> stages;
};

class CpuRaycasterData;

/// Holds what a scene needs prepared once (float voxels, gradients when shading, the classification table) and
/// renders frames from any camera. Rendering is a const function of (this, camera, image settings).
class CpuRaycaster {
public:
    /// Requires scene.volume. Throws volren::Error for settings this renderer cannot honour. The stages that run
    /// are those of make_render_plan(scene, forcing).
    explicit CpuRaycaster(const Scene& scene, const StageForcing& forcing = {});
    ~CpuRaycaster();
    CpuRaycaster(CpuRaycaster&&) noexcept;
    CpuRaycaster& operator=(CpuRaycaster&&) noexcept;

    Image render(const Camera& camera, const ImageSettings& image, const RenderOptions& options = {},
                 RenderStats* stats = nullptr) const;
    double setup_seconds() const;
    const RenderPlan& plan() const;

private:
    std::unique_ptr<CpuRaycasterData> data_;
};

/// Prepares and renders the scene with its own camera and image settings.
Image render_cpu(const Scene& scene, const RenderOptions& options = {}, RenderStats* stats = nullptr);

} // namespace volren
