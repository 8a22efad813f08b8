// EGL without a window: an EGL device (NVIDIA's driver, or Mesa's software device) when the driver lists one,
// else Mesa's surfaceless platform. Rendering goes to framebuffer objects, so no surface is made.
#include <sstream>
#include <string>

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <volren/core/error.h>

#include "contexts.h"

namespace volren::gl {

namespace {

std::string egl_error_text(const char* what) {
    std::ostringstream out;
    out << "egl: " << what << " (EGL error 0x" << std::hex << eglGetError() << ")";
    return out.str();
}

class EglContext final : public GlContext {
public:
    EglContext() {
        const auto get_platform_display =
            reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
        const auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        if (!get_platform_display) throw Error(egl_error_text("eglGetPlatformDisplayEXT is not available"));
        if (query_devices) {
            EGLDeviceEXT devices[8];
            EGLint count = 0;
            if (query_devices(8, devices, &count))
                for (EGLint n = 0; n < count && context_ == EGL_NO_CONTEXT; ++n)
                    try_display(get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[n], nullptr),
                                "device " + std::to_string(n));
        }
        if (context_ == EGL_NO_CONTEXT)
            try_display(get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                        "surfaceless");
        if (context_ == EGL_NO_CONTEXT)
            throw Error("egl: no display gave an OpenGL 4.5 core context (" + failures_ + ")");
    }
    ~EglContext() override {
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(display_, context_);
        eglTerminate(display_);
    }
    void make_current() override {
        if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
            throw Error(egl_error_text("cannot make the context current (no surfaceless support?)"));
    }
    Procedure procedure(const char* name) const override { return eglGetProcAddress(name); }
    GlContextKind kind() const override { return GlContextKind::egl; }
    std::string description() const override {
        const char* vendor = eglQueryString(display_, EGL_VENDOR);
        return "egl " + platform_ + (vendor ? std::string(" (") + vendor + ")" : std::string());
    }

private:
    // Tries one display: initialise, bind OpenGL, create a 4.5 core context, make it current. On failure the
    // display is released and the reason appended to failures_.
    void try_display(EGLDisplay display, const std::string& name) {
        auto fail = [&](const char* what) {
            failures_ += (failures_.empty() ? "" : "; ") + name + ": " + egl_error_text(what).substr(5);
            if (display != EGL_NO_DISPLAY) eglTerminate(display);
        };
        if (display == EGL_NO_DISPLAY) return fail("no display");
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display, &major, &minor)) return fail("cannot initialise");
        if (!eglBindAPI(EGL_OPENGL_API)) return fail("cannot bind the OpenGL API");
        const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                            EGL_NONE};
        EGLConfig config = nullptr;
        EGLint configs = 0;
        // Mesa's surfaceless contexts need no config; NVIDIA's device contexts want one.
        if (!eglChooseConfig(display, config_attributes, &config, 1, &configs) || configs == 0) config = nullptr;
        const EGLint context_attributes[] = {
            EGL_CONTEXT_MAJOR_VERSION,           4,       EGL_CONTEXT_MINOR_VERSION, 5, EGL_CONTEXT_OPENGL_PROFILE_MASK,
            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        const EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
        if (context == EGL_NO_CONTEXT) return fail("cannot create an OpenGL 4.5 core context");
        if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
            eglDestroyContext(display, context);
            return fail("cannot make a surfaceless context current");
        }
        display_ = display;
        context_ = context;
        platform_ = name;
    }

    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    std::string platform_;
    std::string failures_;
};

}  // namespace

std::unique_ptr<GlContext> create_egl_context() {
    return std::make_unique<EglContext>();
}

}  // namespace volren::gl
