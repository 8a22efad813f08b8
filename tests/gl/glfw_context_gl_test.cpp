// The GLFW window context drives the GL renderers like the headless contexts do. Needs a display (ctest runs it
// under xvfb-run); without one every test is skipped.

#include <cmath>

#include <gtest/gtest.h>

#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/gl/renderer.h>

#include "glfw_context.h"
#include "support/image_checks.h"

namespace volren {
namespace {

Scene sphere_scene() {
    Scene scene;
    GeneratorOptions options;
    options.dims = {32, 32, 32};
    scene.volume = std::make_shared<const Volume>(generate("sphere", options));
    scene.transfer_function.points = {{0, {1, 1, 1}, 0}, {100, {1, 0.6, 0.3}, 0.0}, {160, {1, 0.8, 0.6}, 0.9}};
    scene.shading = PhongShading{};
    scene.renderer = RendererKind::gl3d;
    scene.image = {48, 40, {0.1, 0.1, 0.1}};
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    return scene;
}

TEST(GlfwContext, RendersTheSameImageAsAHeadlessContext) {
    std::unique_ptr<viewer::GlfwContext> window;
    try {
        window = std::make_unique<viewer::GlfwContext>(64, 64, "volren test", false);
    } catch (const Error& e) {
        GTEST_SKIP() << "no window context: " << e.what();
    }
    const Scene scene = sphere_scene();
    RenderStats stats;
    GlRenderer in_window(scene, *window);
    const Image windowed = in_window.render(resolve_camera(scene), scene.image, {}, &stats);
    EXPECT_NE(stats.gl.value().context.find("glfw"), std::string::npos);
    const auto headless = create_gl_context();
    GlRenderer off_screen(scene, *headless);
    const Image reference = off_screen.render(resolve_camera(scene), scene.image);
    const double rmse = test::rmse(windowed, reference);
    // The same rasteriser behind GLX and EGL: only float rounding may differ.
    EXPECT_LT(rmse, 1e-4);
    EXPECT_GT(reference.at(24, 20).a, 0.5f);
}

}  // namespace
}  // namespace volren
