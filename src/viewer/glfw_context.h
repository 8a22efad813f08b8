#pragma once
// A GLFW window with an OpenGL 4.5 core context, behind the same GlContext interface as the headless contexts:
// the GL renderers draw into it exactly as into EGL or OSMesa. Only the viewer layer includes GLFW.

#include <memory>
#include <string>

#include <volren/gl/context.h>

struct GLFWwindow;

namespace volren::viewer {

class GlfwContext final : public GlContext {
public:
    /// Opens a window (hidden when visible is false) of the given size with a 4.5 core context, current on the
    /// calling thread. Throws volren::Error when GLFW cannot initialise (no display) or the context is refused.
    GlfwContext(int width, int height, const std::string& title, bool visible = true);
    ~GlfwContext() override;

    void make_current() override;
    Procedure procedure(const char* name) const override;
    GlContextKind kind() const override { return GlContextKind::glfw; }
    std::string description() const override;

    GLFWwindow* window() const { return window_; }
    /// True when the context was made robust (GLFW_LOSE_CONTEXT_ON_RESET), so that a reset is reported.
    bool reports_context_loss() const { return reports_context_loss_; }

private:
    GLFWwindow* window_ = nullptr;
    bool reports_context_loss_ = false;
};

}  // namespace volren::viewer
