#pragma once
// Internal: what GlRenderer (include/volren/gl/renderer.h) holds: one renderer of a scene in one context, the
// slicing renderers (slicing_renderer.h: gl2d in stack_renderer.cpp, gl3d in view_slice_renderer.cpp) or the
// raycaster (gl_raycaster.cpp). One virtual call per frame.

#include <memory>
#include <optional>

#include <volren/gl/renderer.h>

namespace volren {

class GlRendererState {
public:
    virtual ~GlRendererState() = default;
    /// Fills stats (when given) with the common figures and stats->gl.
    virtual Image render(const Camera& camera, const ImageSettings& settings, RenderStats* stats) = 0;
    /// Rebuilds the classification for new functions of the same kind (checked by GlRenderer).
    virtual void set_transfer_functions(const TransferFunction1D& function,
                                        const std::optional<TransferFunction2D>& function_2d,
                                        const std::optional<GradientOpacity>& gradient_opacity) = 0;
    virtual const RenderPlan& plan() const = 0;
    virtual double setup_seconds() const = 0;
};

namespace gl {
/// gl2d and gl3d (slicing_renderer.cpp).
std::unique_ptr<GlRendererState> make_slicing_renderer(const Scene& scene, GlContext& context);
/// glray (gl_raycaster.cpp).
std::unique_ptr<GlRendererState> make_raycaster(const Scene& scene, GlContext& context);
}  // namespace gl

}  // namespace volren
