// Optical models' rules, shadows (thesis eq. 3.7) against closed forms, and the render plan: a stage the scene does
// not need does not run and holds no memory, and forcing it on changes no pixel.

#include <volren/cpu/raycaster.h>
#include <volren/core/scene_file.h>
#include <volren/core/render_plan.h>

#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <volren/core/error.h>
#include <volren/core/generators.h>

#include "support/engine_scene.h"

namespace volren {
namespace {

Camera side_camera(glm::dvec3 centre, double height) {
    Camera camera;
    camera.projection = Projection::orthographic;
    camera.position = centre + glm::dvec3(0, -100, 0);
    camera.look_at = centre;
    camera.up = {0, 0, 1};
    camera.height = height;
    return camera;
}

// A constant box (21 x 17 x 33 unless told) seen from -y, unshaded: every ray is horizontal, so the transmittance
// towards a light straight above (+z) is constant along it and the image has a closed form.
Scene constant_box(double alpha, glm::ivec3 dims = {21, 17, 33}) {
    Scene scene;
    GeneratorOptions options;
    options.dims = dims;
    options.value = 100.0;
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, {0.9, 0.5, 0.1}, alpha}, {255.0, {0.9, 0.5, 0.1}, alpha}};
    scene.sampling.early_termination = 1.0;
    scene.image = {2 * dims.x, 2 * dims.z, {0.2, 0.4, 0.9}};
    scene.camera = side_camera(glm::dvec3(dims - 1) / 2.0, dims.z);
    return scene;
}

bool same_pixels(const Image& a, const Image& b) {
    return a.pixels().size() == b.pixels().size() &&
           std::memcmp(a.pixels().data(), b.pixels().data(), a.pixels().size() * sizeof(glm::vec4)) == 0;
}

Scene engine(bool shaded) {
    return test::engine_scene(shaded, 60, 44);
}

const StageMeasurement* measured(const RenderStats& stats, std::string_view name) {
    for (const StageMeasurement& stage : stats.stages)
        if (stage.name == name) return &stage;
    return nullptr;
}

// Eq. 3.7 for a light straight above: a sample at height z receives exp(-tau (z_max - z)); the ray through it
// (chord L = 16 along y) composites c * exp(-tau (z_max - z)) * (1 - T_view) + background * T_view.
// from_side: the light is along +x instead (distance 20 - x), which stores the light volume in another axis order.
void expect_shadowed_box(Shadows::Quality quality, double tolerance, bool from_side = false,
                         glm::ivec3 dims = {21, 17, 33}) {
    const double alpha = 0.05;
    Scene scene = constant_box(alpha, dims);
    const glm::dvec3 far_corner(dims - 1);
    // Diffuse only: a constant volume has no gradient, which Phong lights as facing the light (factor 1), so the
    // colour reaching the viewer is the TF's times the light's transmittance alone.
    scene.shading = PhongShading{0.0, 1.0, 0.0, 1.0, false, from_side ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 0, 1)};
    scene.shadows = Shadows{quality};
    const CpuRaycaster raycaster(scene);
    RenderStats stats;
    const Image image = raycaster.render(std::get<Camera>(scene.camera), scene.image, {}, &stats);
    ASSERT_NE(measured(stats, "light_volume"), nullptr);
    EXPECT_FALSE(measured(stats, "light_volume")->per_frame) << "a fixed light's volume is built once";

    const double tau = -std::log(1.0 - alpha);
    const CameraRays rays(std::get<Camera>(scene.camera), scene.image.width, scene.image.height);
    double worst = 0.0;
    int checked = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const Ray ray = rays.pixel_ray(x, y);
            const glm::dvec3 p = ray.origin;
            if (p.x <= 0.0 || p.x >= far_corner.x || p.z <= 0.0 || p.z >= far_corner.z) continue;
            const double view_transmittance = std::pow(1.0 - alpha, far_corner.y);
            const double light_transmittance = std::exp(-tau * (from_side ? far_corner.x - p.x : far_corner.z - p.z));
            for (int channel = 0; channel < 3; ++channel) {
                const double colour = glm::dvec3(0.9, 0.5, 0.1)[channel];
                const double expected = colour * light_transmittance * (1.0 - view_transmittance) +
                                        scene.image.background[channel] * view_transmittance;
                const double error = std::abs(image.at(x, y)[channel] - expected);
                worst = std::max(worst, error);
                ASSERT_LE(error, tolerance) << "pixel " << x << "," << y << " z " << p.z;
            }
            ++checked;
        }
    EXPECT_GT(checked, 1000);
    ::testing::Test::RecordProperty("max_abs_error", std::to_string(worst));
}

// Trilinear interpolation of exp(-tau d) between light cells: relative error (tau h)^2 / 8 for cells h voxels
// apart (tau = 0.051): 3e-4 at high quality (h = 1), 5e-3 at low (h = 4); the thresholds leave a factor 3.
TEST(Shadows, LightStraightAboveMatchesTheClosedForm) {
    expect_shadowed_box(Shadows::Quality::high, 1e-3);
}
TEST(Shadows, LowQualityLightVolumeStaysClose) {
    expect_shadowed_box(Shadows::Quality::low, 1.5e-2);
}
TEST(Shadows, LightFromTheSideMatchesTheClosedForm) {
    expect_shadowed_box(Shadows::Quality::high, 1e-3, true);
}
// 34 voxels along the light (33 intervals, not a multiple of the stride 2 or 4) and 22 across it: with cells on
// every stride-th voxel and the last clamped to the far face, the sweep and the look-up took the short last interval
// for a full one and every shadow was too dark (0.857 of the exact transmittance at low quality). Evenly spaced
// cells are within the interpolation bound above: h = 33/17 (medium), 33/9 (low) voxels.
TEST(Shadows, CoarseLightCellsOffTheStrideMatchTheClosedForm) {
    for (bool from_side : {false, true}) {
        SCOPED_TRACE(from_side ? "light along +x" : "light along +z");
        expect_shadowed_box(Shadows::Quality::medium, 4e-3, from_side, {22, 17, 34});
        expect_shadowed_box(Shadows::Quality::low, 1.5e-2, from_side, {22, 17, 34});
    }
}

// An oblique light: the transmittance is exp(-tau d) with d the distance to the box along the light. d has a kink
// along the line from the box's top edge where the exit face changes from the top to the side; interpolating
// between light cells rounds that kink (error about tau * |d'| * h / 2 of the colour, |d'| = 2.2 here), so near it
// the check is 3%. Elsewhere each of the sweep's up to 22 bilinear steps (half a cell across) blurs the curved
// exp(-tau d) by up to (1/8) tau^2 |d'|^2 T, about 1.6e-3 of the light, half of it reaching the pixel: 1.2%.
TEST(Shadows, ObliqueLightMatchesTheDistanceToTheBox) {
    const double alpha = 0.05;
    Scene scene = constant_box(alpha);
    const glm::dvec3 to_light = glm::normalize(glm::dvec3(1, 0, 2));
    scene.shading = PhongShading{0.0, 1.0, 0.0, 1.0, false, to_light};
    scene.shadows = Shadows{};
    const Image image = render_cpu(scene);
    const double tau = -std::log(1.0 - alpha);
    const CameraRays rays(std::get<Camera>(scene.camera), scene.image.width, scene.image.height);
    double worst_near_kink = 0.0, worst_elsewhere = 0.0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const glm::dvec3 p = rays.pixel_ray(x, y).origin;
            if (p.x <= 0.0 || p.x >= 20.0 || p.z <= 0.0 || p.z >= 32.0) continue;
            const double through_side = (20.0 - p.x) / to_light.x, through_top = (32.0 - p.z) / to_light.z;
            const double distance = std::min(through_side, through_top);
            const double view_transmittance = std::pow(1.0 - alpha, 16.0);
            const double expected = 0.9 * std::exp(-tau * distance) * (1.0 - view_transmittance) +
                                    scene.image.background.r * view_transmittance;
            const double error = std::abs(image.at(x, y).r - expected);
            // Within two voxels (across the light) of the kink line through_side == through_top.
            const bool near_kink = std::abs(through_side - through_top) * to_light.x < 2.0;
            double& worst = near_kink ? worst_near_kink : worst_elsewhere;
            worst = std::max(worst, error);
        }
    EXPECT_LE(worst_near_kink, 0.03);
    EXPECT_LE(worst_elsewhere, 0.012);
    RecordProperty("max_abs_error_near_kink", std::to_string(worst_near_kink));
    RecordProperty("max_abs_error", std::to_string(worst_elsewhere));
}

// A headlight's shadows depend on the view: the light volume is swept per frame, along the view direction.
TEST(Shadows, HeadlightVolumeIsBuiltPerFrame) {
    Scene scene = constant_box(0.05);
    scene.shadows = Shadows{};
    const CpuRaycaster raycaster(scene);
    EXPECT_TRUE(raycaster.plan().light_volume_per_frame);
    RenderStats stats;
    const Image image = raycaster.render(std::get<Camera>(scene.camera), scene.image, {}, &stats);
    const StageMeasurement* light = measured(stats, "light_volume");
    ASSERT_NE(light, nullptr);
    EXPECT_TRUE(light->per_frame);
    EXPECT_EQ(light->bytes, 21u * 17u * 33u * 4u);
    // Light from the camera: a sample at depth s behind the front face receives exp(-tau s), the same as its own
    // attenuation towards the viewer, so the centre pixel is c * integral of tau exp(-2 tau s) ds over [0, 16].
    const double tau = -std::log(0.95);
    const double expected = 0.9 * 0.5 * (1.0 - std::exp(-2.0 * tau * 16.0)) + 0.2 * std::exp(-tau * 16.0);
    EXPECT_NEAR(image.at(21, 33).r, expected, 5e-3);
}

// The sweep runs slice rows in parallel, each cell from the previous slice only: any thread count, the same bits.
TEST(Shadows, ImageIsBitIdenticalForAnyThreadCount) {
    Scene scene = engine(true);
    scene.shading->headlight = false;
    scene.shading->light_direction = glm::normalize(glm::dvec3(-1, 0.5, 2));
    scene.shadows = Shadows{};
    for (Optics optics : {Optics::emission_absorption, Optics::emission}) {
        scene.optics = optics;
        const CpuRaycaster raycaster(scene);
        const Camera camera = resolve_camera(scene);
        const Image one = raycaster.render(camera, scene.image, {.threads = 1, .progress = {}});
        const Image three = raycaster.render(camera, scene.image, {.threads = 3, .progress = {}});
        EXPECT_TRUE(same_pixels(one, three)) << to_string(optics);
        EXPECT_TRUE(same_pixels(one, render_cpu(scene, {.threads = 2, .progress = {}}))) << "a fresh light volume";
    }
}

TEST(Shadows, PreClassifiedAndPreintegratedAgreeWithPost) {
    Scene scene = constant_box(0.05);
    scene.shading = PhongShading{0.0, 1.0, 0.0, 1.0, false, glm::normalize(glm::dvec3(1, 0, 2))};
    scene.shadows = Shadows{};
    const Image post = render_cpu(scene);
    for (Classification classification : {Classification::pre, Classification::preintegrated}) {
        scene.classification = classification;
        const Image other = render_cpu(scene);
        double worst = 0.0;
        for (std::size_t n = 0; n < post.pixels().size(); ++n)
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, double(std::abs(post.pixels()[n][c] - other.pixels()[n][c])));
        // Same light volume, same extinction: only the interpolation of (shadowed) colours differs.
        EXPECT_LE(worst, 5e-3) << to_string(classification);
    }
}

TEST(Optics, NonsenseCombinationsAreRejectedNamingTheKey) {
    const std::string volume = R"("volume": {"generate": "sphere", "dims": [8, 8, 8]},
        "transfer_function": {"type": "1d", "points": [{"value": 0, "rgb": [1, 1, 1], "alpha": 0.5}]})";
    auto message = [&](const std::string& extra) {
        try {
            parse_scene("{" + volume + ", " + extra + "}", "s.json");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_NE(message(R"("optics": "maximum_intensity", "classification": "pre")").find("s.json: optics:"),
              std::string::npos);
    EXPECT_NE(message(R"("optics": "emission", "classification": "preintegrated")").find("optics:"), std::string::npos);
    EXPECT_NE(message(R"("optics": "absorption", "shadows": true)").find("shadows:"), std::string::npos);
    EXPECT_NE(message(R"("optics": "xray")").find("unknown optical model"), std::string::npos);
    EXPECT_NE(message(R"("shadows": {"quality": "ultra"})").find("shadows.quality:"), std::string::npos);
    EXPECT_EQ(message(R"("optics": "emission", "shadows": {"quality": "medium"})"), "accepted");
    EXPECT_EQ(message(R"("shadows": false)"), "accepted");
    // A scene built in code is checked by the renderer too.
    Scene scene = engine(false);
    scene.optics = Optics::maximum_intensity;
    scene.classification = Classification::pre;
    EXPECT_THROW(CpuRaycaster{scene}, Error);
    scene.optics = Optics::emission;
    scene.classification = Classification::preintegrated;
    EXPECT_THROW(CpuRaycaster{scene}, Error);
}

// ---- The render plan ----

/// Renders with and without forcing; the forced stage must run, hold memory, and change no pixel.
void expect_forcing_changes_nothing(const Scene& scene, const StageForcing& forcing, std::string_view stage,
                                    std::uint64_t forced_bytes) {
    const CpuRaycaster plain(scene), forced(scene, forcing);
    ASSERT_NE(plain.plan().stage(stage), nullptr);
    EXPECT_FALSE(plain.plan().stage(stage)->runs) << stage;
    EXPECT_EQ(plain.plan().stage(stage)->estimated_bytes, 0u) << stage;
    EXPECT_TRUE(forced.plan().stage(stage)->runs) << stage;
    RenderStats plain_stats, forced_stats;
    const Camera camera = resolve_camera(scene);
    const Image a = plain.render(camera, scene.image, {}, &plain_stats);
    const Image b = forced.render(camera, scene.image, {}, &forced_stats);
    EXPECT_EQ(measured(plain_stats, stage), nullptr) << stage << " ran though the plan skips it";
    ASSERT_NE(measured(forced_stats, stage), nullptr) << stage;
    EXPECT_EQ(measured(forced_stats, stage)->bytes, forced_bytes) << stage;
    EXPECT_TRUE(same_pixels(a, b)) << "forcing " << stage << " changed the image";
}

TEST(RenderPlan, UnshadedOneDimensionalPostComputesNoGradients) {
    const Scene scene = engine(false);
    expect_forcing_changes_nothing(scene, {.gradients = true}, "gradients", 48u * 48u * 24u * 12u);
}

TEST(RenderPlan, NoLightVolumeWithoutShadows) {
    Scene scene = engine(true);
    scene.shading->headlight = false;
    scene.shading->light_direction = glm::normalize(glm::dvec3(1, 1, 1));
    expect_forcing_changes_nothing(scene, {.light_volume = true}, "light_volume", 48u * 48u * 24u * 4u);
}

TEST(RenderPlan, NoMacrocellsWhenNothingIsTransparent) {
    Scene scene = engine(false);
    scene.transfer_function.points = {{0, {0.2, 0.3, 0.4}, 0.01}, {200, {1, 1, 0.9}, 0.9}};
    expect_forcing_changes_nothing(scene, {.macrocells = true}, "macrocells", 6u * 6u * 3u * 13u);
    // With a transparent range they are built.
    EXPECT_TRUE(make_render_plan(engine(false)).stage("macrocells")->runs);
}

TEST(RenderPlan, AbsorptionShadesNothing) {
    Scene scene = engine(true);
    scene.optics = Optics::absorption;
    const RenderPlan plan = make_render_plan(scene);
    EXPECT_FALSE(plan.stage("shading")->runs);
    EXPECT_EQ(plan.colour_channels, 0);
    expect_forcing_changes_nothing(scene, {.shading = true}, "gradients", 48u * 48u * 24u * 12u);
}

// A grey transfer function composites one channel; three channels give the same bits (r = g = b throughout).
TEST(RenderPlan, GreyColoursCompositeOneChannel) {
    for (bool shaded : {false, true})
        for (Optics optics : {Optics::emission_absorption, Optics::emission}) {
            Scene scene = engine(shaded);
            scene.optics = optics;
            for (auto& point : scene.transfer_function.points)
                point.rgb = glm::dvec3(point.rgb.g);
            const CpuRaycaster grey(scene), rgb(scene, {.colour_channels = true});
            EXPECT_EQ(grey.plan().colour_channels, 1);
            EXPECT_EQ(rgb.plan().colour_channels, 3);
            const Camera camera = resolve_camera(scene);
            const Image a = grey.render(camera, scene.image), b = rgb.render(camera, scene.image);
            EXPECT_TRUE(same_pixels(a, b)) << "shaded " << shaded << " " << to_string(optics);
            EXPECT_GT(a.at(30, 22).r, 0.0f) << "the view must show the volume";
        }
    EXPECT_EQ(make_render_plan(engine(false)).colour_channels, 3);
}

TEST(RenderPlan, MaximumIntensitySkipsMacrocellsAndShading) {
    Scene scene = engine(true);
    scene.optics = Optics::maximum_intensity;
    const RenderPlan plan = make_render_plan(scene);
    EXPECT_FALSE(plan.stage("macrocells")->runs);
    EXPECT_FALSE(plan.stage("gradients")->runs);
    EXPECT_FALSE(plan.stage("shading")->runs);
}

TEST(RenderPlan, MeasuredStagesAreThePlannedOnesWithTheirEstimatedBytes) {
    for (bool shaded : {false, true})
        for (bool shadows : {false, true})
            for (Classification classification :
                 {Classification::post, Classification::pre, Classification::pre_grey, Classification::preintegrated}) {
                Scene scene = engine(shaded);
                scene.classification = classification;
                if (shadows) scene.shadows = Shadows{Shadows::Quality::medium};
                const CpuRaycaster raycaster(scene);
                RenderStats stats;
                raycaster.render(resolve_camera(scene), scene.image, {}, &stats);
                for (const PlannedStage& planned : raycaster.plan().stages) {
                    if (planned.name == "load" || planned.name == "shading" || planned.name == "compositing") continue;
                    const StageMeasurement* stage = measured(stats, planned.name);
                    EXPECT_EQ(stage != nullptr, planned.runs) << planned.name << " " << to_string(classification);
                    if (stage) {
                        EXPECT_EQ(stage->bytes, planned.estimated_bytes) << planned.name;
                        EXPECT_EQ(stage->per_frame, planned.per_frame) << planned.name;
                    }
                }
            }
}

}  // namespace
}  // namespace volren
