#pragma once
// Internal: the platform context factories behind create_gl_context.

#include <memory>

#include <volren/gl/context.h>

namespace volren::gl {

std::unique_ptr<GlContext> create_osmesa_context();
std::unique_ptr<GlContext> create_egl_context();

}  // namespace volren::gl
