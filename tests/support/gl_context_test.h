#pragma once
// The GL tests' context: one GL 4.5 context per test binary (EGL or OSMesa), or, where none can be made, every test
// skipped with the reason (ctest reports them skipped through SKIP_REGULAR_EXPRESSION, not passed).

#include <memory>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include <volren/core/error.h>
#include <volren/gl/context.h>
#include <volren/gl/renderer.h>
#include <volren/cpu/raycaster.h>

namespace volren::test {

/// A context of the kind asked (or the default order), or null with the reason.
inline std::unique_ptr<GlContext> context_or_skip(std::optional<GlContextKind> kind, std::string& reason) {
    try {
        return create_gl_context(kind);
    } catch (const Error& e) {
        reason = e.what();
        return nullptr;
    }
}

/// Both headless contexts (EGL first, then OSMesa) into contexts, or false with the reason when either fails.
inline bool both_headless_contexts(std::unique_ptr<GlContext> (&contexts)[2], std::string& reason) {
    try {
        contexts[0] = create_gl_context(GlContextKind::egl);
        contexts[1] = create_gl_context(GlContextKind::osmesa);
    } catch (const Error& e) {
        reason = e.what();
        return false;
    }
    return true;
}

/// The scene's own camera rendered by a new GlRenderer (gl2d, gl3d or glray, as scene.renderer says) in context.
inline Image render_gl(const Scene& scene, GlContext& context, GlFrameStats* stats = nullptr) {
    GlRenderer renderer(scene, context);
    RenderStats frame;
    Image image = renderer.render(resolve_camera(scene), scene.image, {}, &frame);
    if (stats) *stats = frame.gl.value();
    return image;
}

/// A fixture whose tests share one context, made before the first test and destroyed after the last.
class GlContextTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { context_ = context_or_skip(std::nullopt, skip_reason_).release(); }
    static void TearDownTestSuite() {
        delete context_;
        context_ = nullptr;
    }
    void SetUp() override {
        if (!context_) GTEST_SKIP() << "no OpenGL 4.5 context: " << skip_reason_;
    }
    static inline GlContext* context_ = nullptr;
    static inline std::string skip_reason_;
};

}  // namespace volren::test
