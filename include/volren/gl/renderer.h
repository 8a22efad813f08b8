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
#include <string>

#include <volren/gl/context.h>
#include <volren/core/image.h>
#include <volren/cpu/raycaster.h>
#include <volren/core/scene.h>

namespace volren {

struct GlRenderStats {
    int slices_drawn = 0;     ///< gl2d, gl3d; 0 for glray (its sample counts are in RenderStats)
    std::string framebuffer;  ///< rgba8, rgba16f or rgba32f
    std::string context;      ///< how the context was made
    std::string gl_renderer;  ///< GL_RENDERER
    std::string gl_version;   ///< GL_VERSION
    double upload_seconds = 0.0;  ///< textures and tables, once per renderer
    std::string variant;          ///< the shader variant: gl2d/gl3d their #defines (e.g. "SHADING EMISSION") or "base"; glray its
                                  ///< configuration, e.g. "post 1d trilinear phong skipping early-termination"
    int light_buffer_size = 0;    ///< gl3d with shadows: the light buffer's side in texels (shadows.quality); else 0
    int non_finite_channels = 0;  ///< channels read back as NaN or Inf (shown as 0 in the image): 0 unless a shader errs
};

class GlRendererState;

class GlRenderer {
public:
    /// scene.renderer picks gl2d, gl3d or glray. Uploads the volume and tables into the context (current on this
    /// thread). Throws volren::Error for unsupported settings (gl2d: 1d transfer functions, post-classification,
    /// no shadows; gl3d: post or preintegrated, nearest or trilinear filters; glray: post or preintegrated, nearest,
    /// trilinear or tricubic_bspline filters), a volume beyond GL_MAX_3D_TEXTURE_SIZE /
    /// GL_MAX_ARRAY_TEXTURE_LAYERS, or a shader that fails to compile or link (with the GL log).
    GlRenderer(const Scene& scene, GlContext& context);
    ~GlRenderer();
    GlRenderer(const GlRenderer&) = delete;
    GlRenderer& operator=(const GlRenderer&) = delete;

    /// Throws volren::Error for a camera the scene cannot be rendered from (gl3d with shadows: a perspective camera
    /// inside the volume or so close that its rays cross the half-angle slices in both orders).
    Image render(const Camera& camera, const ImageSettings& image, RenderStats* stats = nullptr,
                 GlRenderStats* gl_stats = nullptr);

    /// Replaces the scene's transfer functions (Scene::transfer_function, Scene::transfer_function_2d) without
    /// uploading the volume again: the classification tables are rebuilt and, for glray, its macrocells are
    /// re-classified against them by a GPU pass. The kind must stay the same (a 1d function, or a 2D type: the
    /// shaders differ); a change of kind throws volren::Error, and the renderer is then unchanged.
    void set_transfer_functions(const TransferFunction1D& function, const std::optional<TransferFunction2D>& function_2d);

private:
    std::unique_ptr<GlRendererState> state_;
    bool two_dimensional_;
};

} // namespace volren
