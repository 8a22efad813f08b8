#pragma once
// The one place that knows every renderer: makes the one a scene names (Scene::renderer).

#include <memory>

#include <volren/core/renderer.h>
#include <volren/core/scene.h>

namespace volren {

class GlContext;

/// The renderer scene.renderer names, prepared for the scene (its volume loaded). The GL renderers draw into
/// gl_context (current on this thread, outliving the renderer). Throws volren::Error for a scene the renderer
/// cannot render (renderer_capabilities.h, then the renderer's own limits), a GL renderer without a context, or a
/// build without the GL backend.
/// cpu_forcing reaches the CPU renderer only (e.g. StageForcing::scalar_kernel).
std::unique_ptr<Renderer> make_renderer(const Scene& scene, GlContext* gl_context = nullptr,
                                        const StageForcing& cpu_forcing = {});

/// Whether this build has the GL renderers (VOLREN_WITH_GL).
bool has_gl_renderers();

}  // namespace volren
