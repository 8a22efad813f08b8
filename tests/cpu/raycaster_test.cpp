#include <volren/cpu/raycaster.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "support/chord_length.h"
#include "support/engine_scene.h"

#include <volren/core/error.h>
#include <volren/core/generators.h>

namespace volren {
namespace {

using test::chord_length;

struct ConstantCase {
    const char* name;
    glm::ivec3 dims;
    glm::dvec3 spacing;
    glm::dvec3 origin;
    Camera camera;
    double step;
    Filter filter;
    double opacity_unit_distance;
};

void PrintTo(const ConstantCase& c, std::ostream* out) {
    *out << c.name;
}

Scene constant_scene(const ConstantCase& c, glm::dvec3 colour, double alpha) {
    Scene scene;
    GeneratorOptions options;
    options.dims = c.dims;
    options.spacing = c.spacing;
    options.origin = c.origin;
    options.value = 100.0;
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, colour, alpha}, {255.0, colour, alpha}};
    scene.transfer_function.opacity_unit_distance = c.opacity_unit_distance;
    scene.filter = c.filter;
    scene.sampling.step = c.step;
    scene.sampling.early_termination = 1.0;  // the closed form has no cut-off
    scene.image = {48, 40, {0.2, 0.4, 0.9}};
    scene.camera = c.camera;
    return scene;
}

Camera make_camera(Projection projection, glm::dvec3 position, glm::dvec3 look_at, double height_or_fov) {
    Camera camera;
    camera.projection = projection;
    camera.position = position;
    camera.look_at = look_at;
    camera.up = {0.0, 0.0, 1.0};
    if (std::abs(glm::normalize(look_at - position).z) > 0.99) camera.up = {0.0, 1.0, 0.0};
    if (projection == Projection::orthographic) camera.height = height_or_fov;
    else camera.fov_y = height_or_fov;
    return camera;
}

class ConstantVolume : public ::testing::TestWithParam<ConstantCase> {};

// Renders the constant scene (through EXR and back: the file format must keep the accuracy) and checks every pixel
// against expected(chord) = (r, g, b, alpha), within tolerance relative to max(1, |expected|).
template <class Expected>
void expect_closed_form(const ConstantCase& c, const Scene& scene, const Expected& expected, double tolerance = 1e-4) {
    RenderStats stats;
    const Image image = render_cpu(scene, {}, &stats);
    const auto exr = std::filesystem::path(::testing::TempDir()) /
                     (std::string(c.name) + "_" + std::string(to_string(scene.optics)) + ".exr");
    write_image(image, exr);
    const Image stored = read_image(exr);
    std::filesystem::remove(exr);

    const CameraRays rays(scene.camera.index() == 0 ? std::get<Camera>(scene.camera) : resolve_camera(scene),
                          scene.image.width, scene.image.height);
    int hits = 0;
    double worst = 0.0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const Ray ray = rays.pixel_ray(x, y);
            const double chord =
                chord_length(ray.origin, ray.direction, scene.volume->bounds_min(), scene.volume->bounds_max());
            hits += chord > 0.0;
            const glm::dvec4 want = expected(chord);
            for (int channel = 0; channel < 4; ++channel) {
                const double error = std::abs(stored.at(x, y)[channel] - want[channel]);
                worst = std::max(worst, error);
                ASSERT_LE(error, tolerance * std::max(1.0, std::abs(want[channel])))
                    << "pixel " << x << "," << y << " channel " << channel << " chord " << chord;
            }
        }
    EXPECT_GT(hits, image.width() * image.height() / 8) << "the view must actually cover the volume";
    EXPECT_EQ(stats.rays, static_cast<std::uint64_t>(hits));
    ::testing::Test::RecordProperty("max_abs_error", std::to_string(worst));
}

// Every pixel must be c*(1 - T) + background*T with T = (1-alpha)^(L/opacity_unit_distance), L the ray's chord.
TEST_P(ConstantVolume, MatchesTheClosedFormEmissionAbsorption) {
    const ConstantCase& c = GetParam();
    const glm::dvec3 colour(0.9, 0.5, 0.1);
    const double alpha = 0.05;
    const Scene scene = constant_scene(c, colour, alpha);
    expect_closed_form(c, scene, [&](double chord) {
        const double transmittance = std::pow(1.0 - alpha, chord / c.opacity_unit_distance);
        return glm::dvec4(colour * (1.0 - transmittance) + scene.image.background * transmittance, 1.0 - transmittance);
    });
}

// Thesis eq. 3.2: background * exp(-tau L) with tau = -ln(1 - alpha) / opacity_unit_distance; no colour.
TEST_P(ConstantVolume, MatchesTheClosedFormAbsorption) {
    const ConstantCase& c = GetParam();
    const double alpha = 0.05;
    Scene scene = constant_scene(c, {0.9, 0.5, 0.1}, alpha);
    scene.optics = Optics::absorption;
    expect_closed_form(c, scene, [&](double chord) {
        const double transmittance = std::exp(std::log(1.0 - alpha) / c.opacity_unit_distance * chord);
        return glm::dvec4(scene.image.background * transmittance, 1.0 - transmittance);
    });
}

// Thesis eq. 3.4: background + colour * tau * L, nothing attenuated (the sum exceeds 1 on long chords: EXR keeps it).
TEST_P(ConstantVolume, MatchesTheClosedFormEmission) {
    const ConstantCase& c = GetParam();
    const glm::dvec3 colour(0.9, 0.5, 0.1);
    const double alpha = 0.05;
    Scene scene = constant_scene(c, colour, alpha);
    scene.optics = Optics::emission;
    const double tau = -std::log(1.0 - alpha) / c.opacity_unit_distance;
    expect_closed_form(c, scene,
                       [&](double chord) { return glm::dvec4(scene.image.background + colour * tau * chord, 0.0); });
}

// MIP of a constant volume: the transfer function at that value, its own opacity, wherever a ray enters.
TEST_P(ConstantVolume, MaximumIntensityIsTheClassifiedConstant) {
    const ConstantCase& c = GetParam();
    const glm::dvec3 colour(0.9, 0.5, 0.1);
    const double alpha = 0.3;
    Scene scene = constant_scene(c, colour, alpha);
    scene.optics = Optics::maximum_intensity;
    expect_closed_form(c, scene, [&](double chord) {
        const double a = chord > 0.0 ? alpha : 0.0;
        return glm::dvec4(colour * a + scene.image.background * (1.0 - a), a);
    });
}

const ConstantCase constant_cases[] = {
    {"axis_aligned",
     {21, 17, 33},
     {1, 1, 1},
     {0, 0, 0},
     make_camera(Projection::orthographic, {10, 8, 100}, {10, 8, 16}, 40.0),
     0.5,
     Filter::trilinear,
     1.0},
    {"oblique",
     {21, 17, 33},
     {1, 1, 1},
     {0, 0, 0},
     make_camera(Projection::orthographic, {60, -40, 50}, {10, 8, 16}, 60.0),
     0.5,
     Filter::trilinear,
     1.0},
    {"oblique_nearest_partial_steps",
     {21, 17, 33},
     {1, 1, 1},
     {0, 0, 0},
     make_camera(Projection::orthographic, {-30, 70, -20}, {10, 8, 16}, 60.0),
     0.37,
     Filter::nearest,
     3.0},
    {"anisotropic_off_origin",
     {16, 24, 9},
     {0.3, 0.7, 2.5},
     {1e3, -500, 20},
     make_camera(Projection::orthographic, {1e3 - 20, -500 - 15, 60}, {1e3 + 2.25, -500 + 8, 30}, 40.0),
     0.5,
     Filter::trilinear,
     2.5},
    {"perspective",
     {21, 17, 33},
     {1, 1, 1},
     {0, 0, 0},
     make_camera(Projection::perspective, {50, -60, 40}, {10, 8, 16}, 35.0),
     0.25,
     Filter::trilinear,
     1.0},
    {"camera_inside",
     {21, 17, 33},
     {1, 1, 1},
     {0, 0, 0},
     make_camera(Projection::perspective, {9.5, 7.25, 15.5}, {20, 17, 16}, 80.0),
     0.5,
     Filter::trilinear,
     1.0},
    {"ray_parallel_to_faces",
     {8, 8, 8},
     {1, 1, 1},
     {0, 0, 0},
     make_camera(Projection::orthographic, {3.5, -20, 3.5}, {3.5, 0, 3.5}, 7.0),
     1.0,
     Filter::trilinear,
     1.0},
};

INSTANTIATE_TEST_SUITE_P(Views, ConstantVolume, ::testing::ValuesIn(constant_cases),
                         [](const auto& info) { return std::string(info.param.name); });

using test::engine_scene;

TEST(CpuRaycaster, ImageIsBitIdenticalForAnyThreadCount) {
    for (bool shaded : {false, true}) {
        const Scene scene = engine_scene(shaded);
        const CpuRaycaster raycaster(scene);
        const Camera camera = resolve_camera(scene);
        RenderStats one_stats, many_stats;
        const Image one = raycaster.render(camera, scene.image, {.threads = 1, .progress = {}}, &one_stats);
        for (int threads : {2, 3, 7}) {
            const Image many = raycaster.render(camera, scene.image, {.threads = threads, .progress = {}}, &many_stats);
            ASSERT_EQ(std::memcmp(one.pixels().data(), many.pixels().data(), one.pixels().size() * sizeof(glm::vec4)),
                      0)
                << threads << " threads";
            EXPECT_EQ(one_stats.samples, many_stats.samples);
            EXPECT_EQ(one_stats.rays, many_stats.rays);
        }
        EXPECT_GT(one_stats.samples, 0u);
    }
}

TEST(CpuRaycaster, CountsSamplesPerChord) {
    // Orthographic rays along -z through a box 9 deep: ceil(9 / 0.5) = 18 samples each, no early termination.
    Scene scene;
    GeneratorOptions options;
    options.dims = {5, 5, 10};
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, {1, 1, 1}, 0.01}};
    scene.sampling = {0.5, 1.0};
    scene.image = {4, 4, {0, 0, 0}};
    scene.camera = make_camera(Projection::orthographic, {2, 2, 50}, {2, 2, 0}, 3.0);
    RenderStats stats;
    render_cpu(scene, {}, &stats);
    EXPECT_EQ(stats.rays, 16u);
    EXPECT_EQ(stats.samples, 16u * 18u);
    // An opaque function stops every ray at its first sample.
    scene.transfer_function.points = {{0.0, {1, 1, 1}, 1.0}};
    scene.sampling.early_termination = 0.99;
    render_cpu(scene, {}, &stats);
    EXPECT_EQ(stats.samples, 16u);
}

TEST(CpuRaycaster, NonFiniteVoxelsAreTransparentAndNeverReachPixels) {
    Scene scene;
    auto volume = std::make_shared<Volume>(glm::ivec3(9, 9, 9), ScalarType::float32);
    for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 9; ++i) {
                double v = 50.0 + i;
                if (i == 4) v = std::numeric_limits<double>::quiet_NaN();
                if (j == 2 && k == 3) v = std::numeric_limits<double>::infinity();
                if (j == 6 && k == 3) v = -std::numeric_limits<double>::infinity();
                volume->set_value(i, j, k, v);
            }
    scene.volume = volume;
    scene.transfer_function.points = {{0.0, {1, 0.5, 0.2}, 0.2}, {100.0, {0.2, 0.5, 1}, 0.6}};
    scene.shading = PhongShading{};
    scene.image = {40, 40, {0.3, 0.3, 0.3}};
    for (Filter filter : {Filter::nearest, Filter::trilinear}) {
        scene.filter = filter;
        for (double azimuth : {0.0, 37.0, 90.0}) {
            scene.camera = OrbitView{azimuth, 15.0, 1.0};
            const Image image = render_cpu(scene);
            for (const glm::vec4& pixel : image.pixels())
                for (int c = 0; c < 4; ++c) {
                    ASSERT_TRUE(std::isfinite(pixel[c]));
                    ASSERT_GE(pixel[c], 0.0f);
                    ASSERT_LE(pixel[c], 1.0f);
                }
        }
    }
    // Looking down the NaN slab (x = 4) edge-on along -x... a ray inside the plane i = 4 sees only NaN
    // reconstructions under nearest filtering, so it keeps the background.
    scene.filter = Filter::nearest;
    scene.shading.reset();
    scene.camera = make_camera(Projection::orthographic, {4, 4.5, 50}, {4, 4.5, 0}, 0.001);
    scene.image = {1, 1, {0.3, 0.3, 0.3}};
    const Image column = render_cpu(scene);
    EXPECT_EQ(column.at(0, 0), glm::vec4(0.3f, 0.3f, 0.3f, 0.0f));
}

TEST(CpuRaycaster, RejectsAStepThatWouldNeverFinish) {
    Scene scene = engine_scene(false);
    scene.sampling.step = 1e-9;
    EXPECT_THROW(CpuRaycaster{scene}, Error);
}

TEST(CpuRaycaster, ShadedSurfaceFacesTheHeadlight) {
    // A sphere seen head-on with a headlight: the centre pixel is brightest (normal towards the viewer).
    Scene scene;
    GeneratorOptions options;
    options.dims = {33, 33, 33};
    scene.volume = std::make_shared<const Volume>(generate("sphere", options));
    scene.transfer_function.points = {{0, {1, 1, 1}, 0}, {100, {1, 1, 1}, 0}, {101, {1, 1, 1}, 1}};
    scene.shading = PhongShading{0.1, 0.9, 0.0, 1.0};
    scene.image = {33, 33, {0, 0, 0}};
    scene.camera = OrbitView{0.0, 0.0, 1.0};
    const Image image = render_cpu(scene);
    const float centre = image.at(16, 16).r;
    EXPECT_GT(centre, 0.9f);
    EXPECT_LT(image.at(8, 16).r, centre);
    EXPECT_LT(image.at(16, 24).r, centre);
}

}  // namespace
}  // namespace volren
