#pragma once
// The OpenGL renderers, on OpenGL 4.5 core. The slicing renderers of the thesis's second half (Jonsson 2005,
// ch. 6-7):
//  - gl2d: three stacks of axis-aligned 2D slices, the stack most facing the view drawn back to front;
//  - gl3d: one 3D texture cut by view-aligned slice polygons, back to front; with shadows, by half-angle slices
//    drawn alternately into the eye buffer and a light buffer (Kniss et al. 2002/2003, src/gl/half_angle.h).
// Both classify by a dependent texture lookup after interpolation, shade per fragment with the gradient stored
// beside the scalar, and blend premultiplied colours with glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA) into a
// framebuffer object of the scene's precision. And the hardware raycaster the thesis's section 6.5 looks ahead to
// (Krüger & Westermann 2003, Röttger et al. 2003):
//  - glray: one fragment per pixel marches its ray front to back through the 3D texture in a single pass, with
//    the CPU raycaster's sample lattice, tables, shading and compositing, early ray termination and empty-space
//    skipping over a min-max macrocell grid classified on the GPU; with shadows, the CPU's light volume, swept on
//    the GPU (src/gl/light_volume.h).
// Same scene conventions (camera, light, TF, background) as the CPU raycaster.

#include <memory>
#include <optional>

#include <volren/core/image.h>
#include <volren/core/renderer.h>
#include <volren/core/scene.h>
#include <volren/gl/context.h>

namespace volren {

class GlRendererState;

class GlRenderer final : public Renderer {
public:
    /// scene.renderer picks gl2d, gl3d or glray. Uploads the volume and tables into the context (current on this
    /// thread). Throws volren::Error for settings the renderer cannot honour (renderer_capabilities.h), a volume
    /// beyond GL_MAX_3D_TEXTURE_SIZE / GL_MAX_ARRAY_TEXTURE_LAYERS, a table beyond GL_MAX_TEXTURE_BUFFER_SIZE, or a
    /// shader that fails to compile or link (with the GL log).
    GlRenderer(const Scene& scene, GlContext& context);
    ~GlRenderer() override;

    RendererKind kind() const override { return kind_; }
    /// The tables are rebuilt and uploaded; glray's macrocells are re-classified against them by a GPU pass.
    void set_transfer_functions(const TransferFunction1D& function,
                                const std::optional<TransferFunction2D>& function_2d,
                                const std::optional<GradientOpacity>& gradient_opacity) override;
    const RenderPlan& plan() const override;
    double setup_seconds() const override;

protected:
    /// Throws volren::Error for a camera the scene cannot be rendered from (gl3d with shadows: a perspective camera
    /// inside the volume or so close that its rays cross the half-angle slices in both orders). stats->gl holds the
    /// GL figures.
    Image render_frame(const Camera& camera, const ImageSettings& image, const RenderOptions& options,
                       RenderStats* stats) override;

private:
    RendererKind kind_;
    std::unique_ptr<GlRendererState> state_;
    bool two_dimensional_;
    bool gradient_opacity_;  ///< the scene has gradient opacity (set_transfer_functions keeps it so)
};

}  // namespace volren
