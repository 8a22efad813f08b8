#pragma once
// Headless OpenGL 4.5 core contexts, kept apart from rendering: a renderer takes any GlContext.
//
// A context is current on one thread only: create, render and destroy it on the same thread.

#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace volren {

enum class GlContextKind {
    egl,     ///< EGL without a window: the NVIDIA or Mesa device platform, else Mesa's surfaceless platform
    osmesa,  ///< Mesa's off-screen rendering (llvmpipe); removed in Mesa 25.1, kept behind this interface
    glfw,    ///< a GLFW window (src/viewer/glfw_context.h): made by the viewer, not by create_gl_context
};

std::string_view to_string(GlContextKind kind);
std::optional<GlContextKind> parse_gl_context_kind(std::string_view name);

class GlContext {
public:
    using Procedure = void (*)();
    virtual ~GlContext() = default;
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    /// Makes the context current on the calling thread. Throws volren::Error on failure.
    virtual void make_current() = 0;
    /// The address of a GL function for the glad loader (nullptr when unknown).
    virtual Procedure procedure(const char* name) const = 0;
    virtual GlContextKind kind() const = 0;
    /// How the context was made (platform, device), for --stats.
    virtual std::string description() const = 0;

protected:
    GlContext() = default;
};

/// An OpenGL 4.5 core context of the given kind, current on the calling thread. Without a kind: EGL when it gives
/// a context, else OSMesa. Throws volren::Error naming what failed (with the platform's error code).
std::unique_ptr<GlContext> create_gl_context(std::optional<GlContextKind> kind = std::nullopt);

}  // namespace volren
