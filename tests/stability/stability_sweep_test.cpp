// The generated stability sweep (issue 14): lattices whose chord over the step lands on or next to a whole number
// of steps, every opacity from opaque to nearly transparent, every classification, optical model and renderer,
// axis-aligned and oblique views, early termination off. Every pixel must be finite, and where the constant medium
// has a closed form the pixel must meet it.
//
// The case that started it: a constant 10^3 volume, spacing 0.9, step 0.3 (0.27 world), opacity 1, looked at along
// an axis: the chord 8.1 is 30 steps, the quotient rounds up to 31 and leaves a last segment of length 0, whose
// shortened opacity was log1p(-1) * 0 = NaN on a third of the pixels.
//
// Closed forms for a white medium of unit-distance opacity a over the chord L of a pixel's ray (computed here
// from the ray and the box by Liang-Barsky clipping, not by the renderer), T = (1 - a)^L:
//   emission_absorption over black: 1 - T;   absorption over white: T;
//   emission over black: -ln(1 - a) L (a < 1);   maximum_intensity over black: a (one classification of the value).

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/chord_length.h"

#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/cpu/raycaster.h>
#if VOLREN_WITH_GL
#include <volren/gl/context.h>
#include <volren/gl/renderer.h>
#endif

namespace volren {
namespace {

struct Geometry {
    glm::ivec3 dims;
    glm::dvec3 spacing;
};

// Cubes and boxes, isotropic and not, down to two voxels an axis; (10, 0.9) is the reported case.
const std::vector<Geometry> geometries = {
    {{10, 10, 10}, {0.9, 0.9, 0.9}},
    {{2, 2, 2}, {1.0, 1.0, 1.0}},
    {{3, 5, 7}, {0.9, 1.1, 0.7}},
    {{17, 9, 5}, {0.3, 0.3, 1.7}},
};
// Whole numbers of steps along the y chord, and the step nudged by 1e-12 either side (rounding of chord / step
// then lands on either side of the integer).
const std::vector<int> steps_per_chord = {1, 3, 30};
const std::vector<double> nudges = {1.0, 1.0 + 1e-12, 1.0 - 1e-12};
const std::vector<double> opacities = {1.0, 1.0 - 1e-7, 1e-9};
const std::vector<Optics> optical_models = {
    Optics::emission_absorption, Optics::absorption,        Optics::emission, Optics::maximum_intensity,
    Optics::minimum_intensity,   Optics::average_intensity, Optics::additive, Optics::isosurface};
const std::vector<Classification> classifications = {Classification::pre, Classification::pre_grey,
                                                     Classification::post, Classification::preintegrated};

enum class View { along_y, along_z, oblique };
constexpr View views[] = {View::along_y, View::along_z, View::oblique};

Camera view_camera(View view, const Volume& volume) {
    const glm::dvec3 lo = volume.bounds_min(), hi = volume.bounds_max(), centre = 0.5 * (lo + hi);
    const double size = glm::length(hi - lo) * 1.25 + 1.0;
    Camera camera;
    camera.projection = Projection::orthographic;
    camera.look_at = centre;
    camera.height = size;
    switch (view) {
    case View::along_y:
        camera.position = centre - glm::dvec3(0, 10 * size, 0);
        camera.up = {0, 0, 1};
        break;
    case View::along_z:
        camera.position = centre + glm::dvec3(0, 0, 10 * size);
        camera.up = {0, 1, 0};
        break;
    case View::oblique:
        camera.position = centre + glm::dvec3(3, -5, 4) * size;
        camera.up = {0, 0, 1};
        break;
    }
    return camera;
}

std::string describe(const Scene& scene, double alpha, View view) {
    const Volume& v = *scene.volume;
    char text[256];
    std::snprintf(text, sizeof text, "%s %s %s dims %dx%dx%d spacing %g,%g,%g step %.17g alpha %.9g view %d",
                  std::string(to_string(scene.renderer)).c_str(), std::string(to_string(scene.classification)).c_str(),
                  std::string(to_string(scene.optics)).c_str(), v.dims().x, v.dims().y, v.dims().z, v.spacing().x,
                  v.spacing().y, v.spacing().z, scene.sampling.step, alpha, static_cast<int>(view));
    return text;
}

struct Tally {
    long renders = 0, pixels = 0, closed_form_pixels = 0, unsupported = 0;
};

/// The pixel's expected RGB (all three equal) where a closed form holds for this renderer, else nullopt.
/// slicing: gl2d/gl3d, whose slabs need not start or end at the box's faces; they are held to closed forms that do
/// not depend on the chord's exact length (opaque or transparent to within the tolerance), on pixels whose rays
/// cross at least three steps of medium.
std::optional<double> expected_value(Optics optics, double alpha, double chord, double step_world, bool slicing,
                                     double slab_spacing) {
    const double transmittance = alpha >= 1.0 ? 0.0 : std::pow(1.0 - alpha, chord);
    // Where one full step's transmittance is below float's resolution, the step's opacity is stored as exactly 1
    // and a shorter segment (a chord shorter than a step) is then opaque too: a known limit (docs/robustness.md),
    // not held to the closed form.
    if (alpha < 1.0 && std::pow(1.0 - alpha, step_world) < 6e-8 && chord < step_world) return std::nullopt;
    // The slicers need a few slabs across the chord: slabs are step_world (gl3d) or a voxel layer (gl2d) apart.
    if (slicing && chord < 3.0 * slab_spacing) return std::nullopt;
    const bool depends_on_length = alpha > 1e-6 && alpha < 1.0 && transmittance > 1e-5;
    switch (optics) {
    case Optics::emission_absorption:
        if (slicing && depends_on_length) return std::nullopt;
        return 1.0 - transmittance;
    case Optics::absorption:
        if (slicing && depends_on_length) return std::nullopt;
        return transmittance;
    case Optics::emission:
        // A sample's depth comes from its opacity, and a float opacity saturates at a depth of ~16.6
        // (docs/robustness.md): no closed form at alpha = 1 or where one step is deeper than that, nor on the
        // slicers where the depth grows with each slab.
        if (alpha >= 1.0 || -std::log1p(-alpha) * step_world > 15.0 || (slicing && alpha > 1e-6)) return std::nullopt;
        return -std::log1p(-alpha) * chord;
    case Optics::maximum_intensity:
    case Optics::minimum_intensity:
    case Optics::average_intensity:
        return alpha;  // the constant, classified once at unit distance
    // A constant volume: its value normalised to a range of width 0 is 0, and no value is ever crossed.
    case Optics::additive:
    case Optics::isosurface: return 0.0;
    }
    return std::nullopt;
}

/// Renders one scene at every opacity and view with `render` and checks each pixel.
template <class Render>
void check_scene(Scene scene, bool slicing, Tally& tally, const Render& render) {
    const glm::dvec3 spacing = scene.volume->spacing();
    const double step_world = scene.sampling.step * std::min({spacing.x, spacing.y, spacing.z});
    const double slab_spacing = std::max(step_world, std::max({spacing.x, spacing.y, spacing.z}));
    for (double alpha : opacities) {
        scene.transfer_function.points = {{0.0, {1, 1, 1}, alpha}, {255.0, {1, 1, 1}, alpha}};
        for (View view : views) {
            const Camera camera = view_camera(view, *scene.volume);
            const std::optional<Image> image = render(scene, camera);
            if (!image) continue;
            ++tally.renders;
            const CameraRays rays(camera, scene.image.width, scene.image.height);
            const double background = scene.optics == Optics::absorption ? 1.0 : 0.0;
            for (int y = 0; y < image->height(); ++y)
                for (int x = 0; x < image->width(); ++x) {
                    ++tally.pixels;
                    const glm::vec4 pixel = image->at(x, y);
                    for (int c = 0; c < 4; ++c)
                        ASSERT_TRUE(std::isfinite(pixel[c])) << describe(scene, alpha, view) << " pixel " << x << ","
                                                             << y << " channel " << c << " = " << pixel[c];
                    // A pixel is covered when the rays through all four of its corners cross the box, uncovered
                    // when none does; edge pixels are only required to be finite (rasterisation decides them).
                    int crossing = 0;
                    double chord = 0.0;
                    for (double dx : {0.0, 1.0})
                        for (double dy : {0.0, 1.0}) {
                            const Ray corner = rays.ray(x + dx, y + dy);
                            if (test::chord_length(corner.origin, corner.direction, scene.volume->bounds_min(),
                                                   scene.volume->bounds_max()) > 0.0)
                                ++crossing;
                        }
                    const Ray centre = rays.pixel_ray(x, y);
                    chord = test::chord_length(centre.origin, centre.direction, scene.volume->bounds_min(),
                                               scene.volume->bounds_max());
                    std::optional<double> expected;
                    // A float table holds 1 - 1e-7 as 1 - 1.19e-7: both opacities' closed forms are accepted.
                    const double alpha_in_float = static_cast<float>(alpha);
                    std::optional<double> expected_for_float;
                    if (crossing == 0) expected = expected_for_float = background;
                    else if (crossing == 4 && chord > 0.0) {
                        expected = expected_value(scene.optics, alpha, chord, step_world, slicing, slab_spacing);
                        expected_for_float =
                            expected_value(scene.optics, alpha_in_float, chord, step_world, slicing, slab_spacing);
                    }
                    if (!expected || !expected_for_float) continue;
                    ++tally.closed_form_pixels;
                    // Float compositing of up to a few hundred segments: 2e-5 relative to the value (or to 1).
                    double relative = 2e-5;
                    if (scene.optics == Optics::emission && alpha < 1.0) {
                        // Emission's depth per step is -ln(1 - opacity of the step), and that opacity is a float:
                        // two ulps of 1 - opacity, relative to the step's transmittance and depth.
                        const double step_transmittance = std::pow(1.0 - alpha, step_world);
                        relative += 1.2e-7 / (step_transmittance * std::max(-std::log(step_transmittance), 1.0));
                    }
                    const double tolerance =
                        relative * std::max(1.0, *expected) + std::abs(*expected_for_float - *expected);
                    for (int c = 0; c < 3; ++c)
                        ASSERT_NEAR(pixel[c], *expected, tolerance)
                            << describe(scene, alpha, view) << " pixel " << x << "," << y << " chord " << chord;
                }
        }
    }
}

/// Every lattice of the sweep as a scene (volume, step, image), before renderer and pipeline are chosen.
std::vector<Scene> lattice_scenes() {
    std::vector<Scene> scenes;
    for (const Geometry& geometry : geometries) {
        GeneratorOptions options;
        options.dims = geometry.dims;
        options.spacing = geometry.spacing;
        options.value = 100.0;
        auto volume = std::make_shared<const Volume>(generate("constant", options));
        const double smallest = std::min({geometry.spacing.x, geometry.spacing.y, geometry.spacing.z});
        const double chord_y = (geometry.dims.y - 1) * geometry.spacing.y;
        for (int steps : steps_per_chord)
            for (double nudge : nudges) {
                Scene scene;
                scene.volume = volume;
                scene.sampling.step = chord_y / steps / smallest * nudge;
                scene.sampling.early_termination = 1.0;
                scene.image = {24, 24, {0, 0, 0}};
                scenes.push_back(scene);
            }
        // The reported case's own step (0.3 voxel of spacing 0.9).
        if (geometry.dims == glm::ivec3(10) && geometry.spacing == glm::dvec3(0.9)) {
            Scene scene = scenes.back();
            scene.sampling.step = 0.3;
            scenes.push_back(scene);
        }
    }
    return scenes;
}

TEST(StabilitySweep, CpuPixelsAreFiniteAndMeetTheClosedForms) {
    Tally tally;
    for (Scene scene : lattice_scenes())
        for (Classification classification : classifications)
            for (Optics optics : optical_models) {
                // Maximum intensity classifies the largest scalar once: post-classified only; emission has no
                // pre-integrated form. Both are refused by the scene's validation.
                if (reads_unit_distance_opacity(optics) && classification != Classification::post) continue;
                if (optics == Optics::emission && classification == Classification::preintegrated) continue;
                scene.classification = classification;
                scene.optics = optics;
                // Isosurfaces at the constant's own value: never crossed (a ray must pass from one side to the other).
                scene.isosurfaces.values.clear();
                if (optics == Optics::isosurface) scene.isosurfaces.values = {100.0};
                scene.image.background = glm::dvec3(optics == Optics::absorption ? 1.0 : 0.0);
                check_scene(scene, false, tally, [](const Scene& s, const Camera& camera) {
                    return std::optional<Image>(CpuRaycaster(s).render(camera, s.image));
                });
                if (HasFatalFailure()) return;
            }
    std::printf("stability sweep (cpu): %ld renders, %ld pixels, %ld against a closed form\n", tally.renders,
                tally.pixels, tally.closed_form_pixels);
    EXPECT_GT(tally.closed_form_pixels, tally.pixels / 4) << "most covered pixels have a closed form on the CPU";
}

#if VOLREN_WITH_GL
TEST(StabilitySweep, GlPixelsAreFiniteAndMeetTheClosedForms) {
    std::unique_ptr<GlContext> context;
    try {
        context = create_gl_context();
    } catch (const Error& e) {
        GTEST_SKIP() << "no OpenGL 4.5 context: " << e.what();
    }
    struct Configuration {
        const char* renderer;
        Classification classification;
    };
    const Configuration configurations[] = {{"gl2d", Classification::post},
                                            {"gl3d", Classification::post},
                                            {"gl3d", Classification::preintegrated},
                                            {"glray", Classification::post},
                                            {"glray", Classification::preintegrated}};
    Tally tally;
    for (Scene scene : lattice_scenes())
        for (const Configuration& configuration : configurations)
            for (Optics optics : optical_models) {
                scene.renderer = *parse_renderer_kind(configuration.renderer);
                scene.classification = configuration.classification;
                scene.optics = optics;
                // Isosurfaces at the constant's own value: never crossed (a ray must pass from one side to the other).
                scene.isosurfaces.values.clear();
                if (optics == Optics::isosurface) scene.isosurfaces.values = {100.0};
                scene.image.background = glm::dvec3(optics == Optics::absorption ? 1.0 : 0.0);
                // One renderer per lattice and pipeline (the shaders compile once); the opacities are new transfer
                // functions on it. Combinations a renderer does not offer are refused at construction with an
                // error naming the setting: counted, not rendered.
                std::unique_ptr<GlRenderer> renderer;
                try {
                    renderer = std::make_unique<GlRenderer>(scene, *context);
                } catch (const Error&) {
                    ++tally.unsupported;
                    continue;
                }
                const bool slicing = scene.renderer != RendererKind::glray;
                check_scene(scene, slicing, tally, [&](const Scene& s, const Camera& camera) {
                    renderer->set_transfer_functions(s.transfer_function, std::nullopt, std::nullopt);
                    return std::optional<Image>(renderer->render(camera, s.image));
                });
                if (HasFatalFailure()) return;
            }
    std::printf("stability sweep (gl): %ld renders, %ld pixels, %ld against a closed form, %ld pipelines refused\n",
                tally.renders, tally.pixels, tally.closed_form_pixels, tally.unsupported);
    EXPECT_GT(tally.renders, 0);
    EXPECT_GT(tally.closed_form_pixels, tally.pixels / 8);
}
#endif

}  // namespace
}  // namespace volren
