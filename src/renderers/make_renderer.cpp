#include <volren/renderers/make_renderer.h>

#include <string>

#include <volren/core/error.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/cpu/raycaster.h>
#if VOLREN_WITH_GL
#include <volren/gl/renderer.h>
#endif

namespace volren {

bool has_gl_renderers() {
    return VOLREN_WITH_GL != 0;
}

std::unique_ptr<Renderer> make_renderer(const Scene& scene, GlContext* gl_context, const StageForcing& cpu_forcing) {
    require_supported(scene, scene.renderer);
    if (!needs_gl_context(scene.renderer)) return std::make_unique<CpuRaycaster>(scene, cpu_forcing);
    const std::string name(to_string(scene.renderer));
#if VOLREN_WITH_GL
    if (!gl_context) throw Error("renderer " + name + ": needs an OpenGL context");
    return std::make_unique<GlRenderer>(scene, *gl_context);
#else
    (void)gl_context;
    throw Error("renderer " + name + ": this build has no OpenGL backend (VOLREN_WITH_GL=OFF)");
#endif
}

}  // namespace volren
