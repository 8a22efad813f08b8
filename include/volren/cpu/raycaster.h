#pragma once
// The CPU raycaster: one ray per pixel, front-to-back emission-absorption compositing.

#include <memory>
#include <optional>
#include <utility>

#include <volren/core/camera.h>
#include <volren/core/image.h>
#include <volren/core/render_options.h>
#include <volren/core/render_plan.h>
#include <volren/core/render_stats.h>
#include <volren/core/renderer.h>
#include <volren/core/scene.h>

namespace volren {

class CpuRaycasterData;

/// Holds what a scene needs prepared once (float voxels, gradients when shading, the classification tables) and
/// renders frames from any camera. Rendering is a const function of (this, camera, image settings): frames may be
/// rendered from several threads at once, but not while set_transfer_functions runs.
class CpuRaycaster final : public Renderer {
public:
    /// Requires scene.volume. Throws volren::Error for settings this renderer cannot honour. The stages that run
    /// are those of make_render_plan(scene, forcing).
    explicit CpuRaycaster(const Scene& scene, const StageForcing& forcing = {});
    ~CpuRaycaster() override;

    using Renderer::render;
    Image render(const Camera& camera, const ImageSettings& image, const RenderOptions& options = {},
                 RenderStats* stats = nullptr) const;

    RendererKind kind() const override { return RendererKind::cpu; }
    /// Keeps the voxels and gradients; a scene with sampling.max_error is planned again in full (the pilot's step
    /// depends on the transfer function).
    void set_transfer_functions(const TransferFunction1D& function,
                                const std::optional<TransferFunction2D>& function_2d,
                                const std::optional<GradientOpacity>& gradient_opacity) override;
    double setup_seconds() const override;
    const RenderPlan& plan() const override;

protected:
    Image render_frame(const Camera& camera, const ImageSettings& image, const RenderOptions& options,
                       RenderStats* stats) override {
        return std::as_const(*this).render(camera, image, options, stats);
    }

private:
    std::unique_ptr<CpuRaycasterData> data_;
};

/// Prepares and renders the scene with its own camera and image settings.
Image render_cpu(const Scene& scene, const RenderOptions& options = {}, RenderStats* stats = nullptr);

}  // namespace volren
