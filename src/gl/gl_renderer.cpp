// GlRenderer (include/volren/gl/renderer.h): the renderer interface over the slicing renderers
// (slicing_renderer.h: gl2d, gl3d) and the raycaster (gl_raycaster.cpp: glray).

#include <volren/gl/renderer.h>

#include <volren/core/error.h>

#include "renderer_state.h"

namespace volren {

GlRenderer::GlRenderer(const Scene& scene, GlContext& context)
    : kind_(scene.renderer),
      state_(scene.renderer == RendererKind::glray ? gl::make_raycaster(scene, context)
                                                   : gl::make_slicing_renderer(scene, context)),
      two_dimensional_(scene.transfer_function_2d.has_value()),
      gradient_opacity_(scene.gradient_opacity.has_value()) {}
GlRenderer::~GlRenderer() = default;

const RenderPlan& GlRenderer::plan() const {
    return state_->plan();
}
double GlRenderer::setup_seconds() const {
    return state_->setup_seconds();
}

Image GlRenderer::render_frame(const Camera& camera, const ImageSettings& image, const RenderOptions& options,
                               RenderStats* stats) {
    if (options.cancel && options.cancel->load()) return Image(image.width, image.height);
    Image frame = state_->render(camera, image, stats);
    if (options.progress) options.progress(1.0);
    return frame;
}

void GlRenderer::set_transfer_functions(const TransferFunction1D& function,
                                        const std::optional<TransferFunction2D>& function_2d,
                                        const std::optional<GradientOpacity>& gradient_opacity) {
    require_same_transfer_function_kind(two_dimensional_, gradient_opacity_, function_2d, gradient_opacity, kind_);
    state_->set_transfer_functions(function, function_2d, gradient_opacity);
}

}  // namespace volren
