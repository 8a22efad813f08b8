#include <volren/gl/context.h>

#include <string>

#include <volren/core/error.h>

#include "contexts.h"

namespace volren {

std::string_view to_string(GlContextKind kind) {
    switch (kind) {
    case GlContextKind::egl: return "egl";
    case GlContextKind::osmesa: return "osmesa";
    case GlContextKind::glfw: return "glfw";
    }
    return "unknown";
}

std::optional<GlContextKind> parse_gl_context_kind(std::string_view name) {
    for (GlContextKind kind : {GlContextKind::egl, GlContextKind::osmesa})
        if (name == to_string(kind)) return kind;
    return std::nullopt;
}

std::unique_ptr<GlContext> create_gl_context(std::optional<GlContextKind> kind) {
    if (kind == GlContextKind::osmesa) return gl::create_osmesa_context();
    if (kind == GlContextKind::egl) return gl::create_egl_context();
    if (kind == GlContextKind::glfw)
        throw Error("a GLFW window context is made by the viewer (volren::viewer::GlfwContext), not headless");
    try {
        return gl::create_egl_context();
    } catch (const Error& egl_error) {
        try {
            return gl::create_osmesa_context();
        } catch (const Error& osmesa_error) {
            throw Error(std::string("no OpenGL 4.5 context: ") + egl_error.what() + "; " + osmesa_error.what());
        }
    }
}

}  // namespace volren
