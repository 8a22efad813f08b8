#pragma once
// The OpenGL slicing renderers of the thesis's second half (Jonsson 2005, ch. 6-7), on OpenGL 4.5 core:
//  - gl2d: three stacks of axis-aligned 2D slices, the stack most facing the view drawn back to front;
//  - gl3d: one 3D texture cut by view-aligned slice polygons, back to front.
// Both classify by a dependent texture lookup after interpolation, shade per fragment with the gradient stored
// beside the scalar, and blend premultiplied colours with glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA) into a
// framebuffer object of the scene's precision. Same scene conventions (camera, light, TF, background) as the
// CPU raycaster.

#include <memory>
#include <string>

#include <volren/gl_context.h>
#include <volren/image.h>
#include <volren/raycaster.h>
#include <volren/scene.h>

namespace volren {

struct GlRenderStats {
    int slices_drawn = 0;
    std::string framebuffer;  ///< rgba8, rgba16f or rgba32f
    std::string context;      ///< how the context was made
    std::string gl_renderer;  ///< GL_RENDERER
    std::string gl_version;   ///< GL_VERSION
    double upload_seconds = 0.0;  ///< textures and tables, once per renderer
    std::string variant;          ///< the shader variant: its #defines (e.g. "SHADING EMISSION"), or "base"
};

class GlRendererState;

class GlRenderer {
public:
    /// scene.renderer picks gl2d or gl3d. Uploads the volume and tables into the context (current on this thread).
    /// Throws volren::Error for unsupported settings (gl2d: 1d transfer functions, post-classification; gl3d: post
    /// or preintegrated; both: nearest or trilinear filters), a volume beyond GL_MAX_3D_TEXTURE_SIZE /
    /// GL_MAX_ARRAY_TEXTURE_LAYERS, or a shader that fails to compile or link (with the GL log).
    GlRenderer(const Scene& scene, GlContext& context);
    ~GlRenderer();
    GlRenderer(const GlRenderer&) = delete;
    GlRenderer& operator=(const GlRenderer&) = delete;

    Image render(const Camera& camera, const ImageSettings& image, RenderStats* stats = nullptr,
                 GlRenderStats* gl_stats = nullptr);

private:
    std::unique_ptr<GlRendererState> state_;
};

} // namespace volren
