#pragma once
// The interface every renderer implements (cpu, gl2d, gl3d, glray): made for one scene, it renders frames from
// any camera, takes new transfer functions without preparing the volume again, and reports its plan. Made by
// make_renderer (include/volren/renderers/make_renderer.h) from the scene's RendererKind.

#include <optional>

#include <volren/core/camera.h>
#include <volren/core/gradient_opacity.h>
#include <volren/core/image.h>
#include <volren/core/render_options.h>
#include <volren/core/render_plan.h>
#include <volren/core/render_settings.h>
#include <volren/core/render_stats.h>
#include <volren/core/renderer_kind.h>
#include <volren/core/transfer_function.h>
#include <volren/core/transfer_function_2d.h>

namespace volren {

class Renderer {
public:
    virtual ~Renderer() = default;
    Renderer() = default;
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    virtual RendererKind kind() const = 0;

    /// One frame. Throws volren::Error for a camera this renderer cannot render the scene from (gl3d with shadows:
    /// a perspective camera inside the volume), or a GL failure.
    Image render(const Camera& camera, const ImageSettings& image, const RenderOptions& options = {},
                 RenderStats* stats = nullptr) {
        return render_frame(camera, image, options, stats);
    }

    /// Replaces the scene's transfer functions (Scene::transfer_function, Scene::transfer_function_2d,
    /// Scene::gradient_opacity): the
    /// classification tables and what depends on them (macrocell classification, pre-classified voxels, the light
    /// volume) are rebuilt, the volume's values and gradients kept. The kind must stay the same (a 1d function, or
    /// a 2D one, with gradient opacity or without); a change of kind throws volren::Error and leaves the renderer
    /// unchanged. The next frame equals a new renderer's for the edited scene.
    virtual void set_transfer_functions(const TransferFunction1D& function,
                                        const std::optional<TransferFunction2D>& function_2d,
                                        const std::optional<GradientOpacity>& gradient_opacity) = 0;

    /// The stages this renderer runs for its scene (`volren plan`).
    virtual const RenderPlan& plan() const = 0;
    /// Seconds its one-time set-up took (GL: the uploads).
    virtual double setup_seconds() const = 0;

protected:
    virtual Image render_frame(const Camera& camera, const ImageSettings& image, const RenderOptions& options,
                               RenderStats* stats) = 0;
};

/// Throws volren::Error when function_2d's kind (present or not) differs from had_2d, or gradient opacity is added
/// or removed (had_gradient_opacity): the message every renderer gives for such a change (gradients, shader
/// variants and tables depend on them, so a new renderer is made instead).
void require_same_transfer_function_kind(bool had_2d, bool had_gradient_opacity,
                                         const std::optional<TransferFunction2D>& function_2d,
                                         const std::optional<GradientOpacity>& gradient_opacity, RendererKind kind);

}  // namespace volren
