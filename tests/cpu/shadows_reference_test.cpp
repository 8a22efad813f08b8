// The CPU's shadows (the light volume, thesis eq. 3.7) against a brute-force reference that marches a ray to the
// light from every sample (tests/support/shadow_reference.h), at each shadows quality; and the reference itself
// against a closed form. The GL renderers' half: tests/gl/gl_shadows_reference_gl_test.cpp.

#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include <volren/core/generators.h>
#include <volren/cpu/raycaster.h>

#include "support/image_checks.h"
#include "support/shadow_reference.h"

namespace volren {
namespace {

using test::LightSide;
using test::ShadowScene;

// The reference must be eq. 3.7 itself: a constant box (alpha 0.05 per unit, colour 0.9) lit from straight above and
// seen from the side (Phong with the constant volume's zero gradient: factor ambient + T diffuse) has the closed form
// 0.9 (ambient + diffuse exp(-tau (z_max - z))) (1 - T_view) on every row. The midpoint rule at 1/16 voxel is exact
// for a constant medium up to rounding; the limit 1e-6 is float output.
TEST(ShadowReference, MatchesTheClosedFormOfAConstantBox) {
    Scene scene;
    GeneratorOptions options;
    options.dims = {12, 9, 16};
    options.value = 100.0;
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, {0.9, 0.9, 0.9}, 0.05}, {255.0, {0.9, 0.9, 0.9}, 0.05}};
    scene.shading = PhongShading{0.2, 0.8, 0.0, 1.0, false, {0.0, 0.0, 1.0}};
    scene.image = {24, 32, {0.0, 0.0, 0.0}};
    Camera camera;
    camera.projection = Projection::orthographic;
    camera.position = {5.5, -100.0, 7.5};
    camera.look_at = {5.5, 4.0, 7.5};
    camera.up = {0.0, 0.0, 1.0};
    camera.height = 16.0;
    const Image image = test::ShadowReference(scene).render(camera);
    const CameraRays rays(camera, scene.image.width, scene.image.height);
    const double tau = -std::log(0.95);
    int checked = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const glm::dvec3 p = rays.pixel_ray(x, y).origin;
            if (p.x <= 0.0 || p.x >= 11.0 || p.z <= 0.0 || p.z >= 15.0) continue;
            const double expected = 0.9 * (0.2 + 0.8 * std::exp(-tau * (15.0 - p.z))) * (1.0 - std::exp(-tau * 8.0));
            ASSERT_NEAR(image.at(x, y).r, expected, 1e-6) << "pixel " << x << "," << y;
            ++checked;
        }
    EXPECT_GT(checked, 500);
}

// Per scene and light side: the CPU without shadows against the reference without (the floor: primary-ray sampling
// at 1/4 voxel and the 1D table), then with shadows at each quality against the full reference, within
// light_volume_rmse_limit (its reasons are written beside it). Prints the table of docs/effects.md, section 2.
class CpuAgainstReference : public ::testing::TestWithParam<test::ShadowCase> {};

TEST_P(CpuAgainstReference, LightVolumeMeetsEq37) {
    const test::ShadowCase& c = GetParam();
    Scene scene = test::shadow_scene(c.scene, c.side);
    const auto [unlit_reference, lit_reference] = test::reference_images(scene);
    Scene unlit = scene;
    unlit.shadows.reset();
    const Image unlit_image = render_cpu(unlit);
    std::printf("%s %s cpu no shadows: RMSE %.4f max %.4f\n", name(c.scene), name(c.side),
                test::rmse(unlit_reference, unlit_image), test::max_rgb_difference(unlit_reference, unlit_image));
    for (Shadows::Quality quality : {Shadows::Quality::high, Shadows::Quality::medium, Shadows::Quality::low}) {
        scene.shadows = Shadows{quality};
        const Image image = render_cpu(scene);
        const double error = test::rmse(lit_reference, image);
        const std::string quality_name(to_string(quality));
        std::printf("%s %s cpu %s: RMSE %.4f max %.4f\n", name(c.scene), name(c.side), quality_name.c_str(), error,
                    test::max_rgb_difference(lit_reference, image));
        RecordProperty("rmse_" + quality_name, std::to_string(error));
        const std::string case_name =
            std::string("shadows_reference_cpu_") + name(c.scene) + "_" + name(c.side) + "_" + quality_name;
        EXPECT_LE(error, test::light_volume_rmse_limit(c.scene, quality))
            << quality_name << ": " << test::write_comparison_images(case_name, lit_reference, image);
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, CpuAgainstReference, ::testing::ValuesIn(test::shadow_cases), test::shadow_case_name);

}  // namespace
}  // namespace volren
