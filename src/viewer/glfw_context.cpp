#include "glfw_context.h"

#include <mutex>
#include <string>

#include <GLFW/glfw3.h>

#include <volren/core/error.h>

namespace volren::viewer {

namespace {
std::string last_glfw_error() {
    const char* description = nullptr;
    const int code = glfwGetError(&description);
    return description ? std::string(description) + " (GLFW error " + std::to_string(code) + ")" : "unknown GLFW error";
}
}  // namespace

GlfwContext::GlfwContext(int width, int height, const std::string& title, bool visible) {
    // glfwInit is reference-free and idempotent; a failure means no display (or no X/Wayland at all).
    if (!glfwInit()) throw Error("glfw: cannot initialise: " + last_glfw_error());
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SAMPLES, 0);  // no multisampling: it seams the volume's box edges
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    // A robust context reports a reset (a lost context) through glGetGraphicsResetStatus; a driver without
    // robustness refuses the hint, and then the window is opened without it (losing only that report).
    glfwWindowHint(GLFW_CONTEXT_ROBUSTNESS, GLFW_LOSE_CONTEXT_ON_RESET);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    reports_context_loss_ = window_ != nullptr;
    if (!window_) {
        glfwWindowHint(GLFW_CONTEXT_ROBUSTNESS, GLFW_NO_ROBUSTNESS);
        window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    }
    if (!window_) throw Error("glfw: cannot open a window with an OpenGL 4.5 core context: " + last_glfw_error());
    make_current();
}

GlfwContext::~GlfwContext() {
    if (window_) glfwDestroyWindow(window_);
}

void GlfwContext::make_current() {
    glfwMakeContextCurrent(window_);
}

GlContext::Procedure GlfwContext::procedure(const char* name) const {
    return glfwGetProcAddress(name);
}

std::string GlfwContext::description() const {
    int major = glfwGetWindowAttrib(window_, GLFW_CONTEXT_VERSION_MAJOR);
    int minor = glfwGetWindowAttrib(window_, GLFW_CONTEXT_VERSION_MINOR);
    return "glfw window (OpenGL " + std::to_string(major) + "." + std::to_string(minor) + ")";
}

}  // namespace volren::viewer
