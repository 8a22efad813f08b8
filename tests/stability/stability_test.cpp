// The numerical stability suite: every renderer and pipeline, on each hard case, produces finite pixels with every
// channel in [0,1], and meets a known answer wherever the case has one:
//  - a constant medium: c (1 - T) + bg T, T = (1 - alpha)^(L / d), L the ray's chord computed here independently by
//    Liang-Barsky clipping (support/chord_length.h); alpha 1 gives the medium's colour on every covered pixel and
//    alpha 0 the background;
//  - Phong on a zero gradient (every sample of a constant volume): scene.h's documented formula, "a zero gradient
//    gives ambient + diffuse" and no highlight, so the emitted colour is c (ambient + diffuse), computed here from
//    the PhongShading coefficients;
//  - pre_grey composites the luminance of the colour (Rec. 709 weights).
// The few cases with no closed form (varied data, the one-entry spike) say so where they are and assert what they
// can: finite pixels, and that the volume is drawn at all.
//
// Each case runs once per configuration (one ctest entry each): the CPU raycaster with pre, pre_grey, post and
// preintegrated classification; gl2d (post), gl3d and glray (post, preintegrated). Without a GL 4.5 context the GL
// configurations are skipped (GTEST_SKIP, reported by ctest as skipped), never passed. glray marches the CPU's
// lattice and is held to the CPU's bounds; the slicers (gl2d, gl3d) to their own, each with its reason.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/chord_length.h"
#include "support/pixel_ray.h"
#include "support/image_checks.h"

#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/cpu/raycaster.h>
#if VOLREN_WITH_GL
#include "support/gl_context_test.h"
#endif

namespace volren {
namespace {

struct Configuration {
    std::string renderer;
    Classification classification;
    std::string name() const { return renderer + "_" + std::string(to_string(classification)); }
    bool slicer() const { return renderer == "gl2d" || renderer == "gl3d"; }
};

const std::vector<Configuration> configurations = {{"cpu", Classification::pre},
                                                   {"cpu", Classification::pre_grey},
                                                   {"cpu", Classification::post},
                                                   {"cpu", Classification::preintegrated},
                                                   {"gl2d", Classification::post},
                                                   {"gl3d", Classification::post},
                                                   {"gl3d", Classification::preintegrated},
                                                   {"glray", Classification::post},
                                                   {"glray", Classification::preintegrated}};

using test::chord_length;
using test::finite_unit;

/// A constant medium's known answer: its emitted colour (after shading) and its opacity per opacity_unit_distance.
/// The CPU and glray integrate the exact chord (segments shortened to the box): held to 1e-4, which leaves float's
/// compositing error over the few thousand samples at most and no more (measured: below 1e-6). The slicers (gl2d,
/// gl3d) are held to one slice (one_slice, below) unless slicer_bound says otherwise, with its reason.
struct ConstantMedium {
    glm::dvec3 colour;
    double alpha;
    std::optional<double> slicer_bound = std::nullopt;
};
constexpr double exact = 1e-4;

/// The slicers' bound on a constant medium: one slice's opacity times the largest colour-background difference (and
/// never below the CPU's, float's rounding).
/// Their slices need not start or end at a face, so a ray's optical depth can be off by up to one slice: gl3d's
/// slices are sampling.step apart along the view; gl2d's are the voxel planes of the axis nearest the view, up to
/// sqrt(3) plane spacings apart along an oblique ray.
double one_slice(const Scene& scene, const std::string& renderer, glm::dvec3 colour, double alpha) {
    const glm::dvec3 spacing = scene.volume->spacing();
    const double slice_world = renderer == "gl3d" ? scene.sampling.step * std::min({spacing.x, spacing.y, spacing.z})
                                                  : std::sqrt(3.0) * std::max({spacing.x, spacing.y, spacing.z});
    const glm::dvec3 contrast = glm::abs(colour - scene.image.background);
    return std::max({contrast.r, contrast.g, contrast.b}) *
           (1.0 - std::pow(1.0 - alpha, slice_world / scene.transfer_function.opacity_unit_distance));
}

// Issue 14 item 4: the slicers correct a slab's opacity for the step along the central view direction, so under a
// perspective camera a ray at angle phi from it is too transparent by cos(phi). Measured here (docs/testing.md):
// gl3d 0.092 (camera inside, fov 90), gl2d 0.177; the bounds keep a margin over those and still fail a black or
// empty image (errors of 0.5 and more). To be tightened to one_slice when item 4 is fixed.
constexpr double gl3d_perspective = 0.11;
constexpr double gl2d_perspective = 0.21;

/// The colour Phong shading gives a zero gradient (scene.h: ambient + diffuse, no highlight), clamped at 1.
glm::dvec3 lit_by_zero_gradient(glm::dvec3 colour, const PhongShading& phong) {
    return glm::min(colour * (phong.ambient + phong.diffuse), glm::dvec3(1.0));
}

double luminance(glm::dvec3 c) {
    return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}  // Rec. 709

class Stability : public ::testing::TestWithParam<Configuration> {
protected:
    void SetUp() override {
        if (GetParam().renderer == std::string("cpu")) return;
#if VOLREN_WITH_GL
        static std::string reason;
        static const std::unique_ptr<GlContext> shared = test::context_or_skip(std::nullopt, reason);
        context_ = shared.get();
        if (!context_) GTEST_SKIP() << "no OpenGL 4.5 context: " << reason;
#else
        GTEST_SKIP() << "built without GL (VOLREN_WITH_GL off)";
#endif
    }

    /// The scene rendered by this configuration; nullopt where the configuration does not take the scene (a 2D
    /// transfer function on gl2d or with pre-integration: refused by design, not a platform's lack).
    std::optional<Image> render(Scene scene, RenderStats* stats = nullptr) const {
        scene.renderer = *parse_renderer_kind(GetParam().renderer);
        scene.classification = GetParam().classification;
        if (scene.transfer_function_2d &&
            (scene.renderer == RendererKind::gl2d || scene.classification == Classification::preintegrated))
            return std::nullopt;
        // Gradient opacity with pre-integration: refused by design (renderer_capabilities.cpp).
        if (scene.gradient_opacity && scene.classification == Classification::preintegrated) return std::nullopt;
        if (scene.renderer == RendererKind::cpu) return render_cpu(scene, {}, stats);
#if VOLREN_WITH_GL
        GlRenderer renderer(scene, *context_);
        return renderer.render(resolve_camera(scene), scene.image, {}, stats);
#else
        return std::nullopt;
#endif
    }

    /// Renders and checks finite, in [0,1] and within the configuration's bound of the constant medium's closed form;
    /// the error is printed (docs/testing.md records it).
    void expect_constant_medium(const std::string& what, const Scene& scene, const ConstantMedium& medium) const {
        std::optional<Image> image;
        try {
            image = render(scene);
        } catch (const Error& e) {
            ADD_FAILURE() << what << ": " << e.what();
            return;
        }
        if (!image) return;
        EXPECT_TRUE(finite_unit(*image)) << what;
        const Configuration& configuration = GetParam();
        const glm::dvec3 colour = configuration.classification == Classification::pre_grey
                                      ? glm::dvec3(luminance(medium.colour))
                                      : medium.colour;
        const double error = closed_form_error(scene, *image, colour, medium.alpha, configuration.slicer());
        std::printf("stability %s %s: closed-form error %.3g\n", configuration.name().c_str(), what.c_str(), error);
        const double bound = !configuration.slicer() ? exact
                             : medium.slicer_bound
                                 ? *medium.slicer_bound
                                 : std::max(exact, one_slice(scene, configuration.renderer, colour, medium.alpha));
        EXPECT_LE(error, bound) << what;
    }

    /// For a case without a closed form: finite, in [0,1], and the volume drawn (at least min_fraction of the pixels
    /// differ from the background by more than 0.02), so that a black or empty image fails.
    void expect_drawn(const std::string& what, const Scene& scene, double min_fraction) const {
        const std::optional<Image> image = render(scene);
        if (!image) return;
        EXPECT_TRUE(finite_unit(*image)) << what;
        int drawn = 0;
        for (const glm::vec4& p : image->pixels())
            if (glm::length(glm::dvec3(p) - scene.image.background) > 0.02) ++drawn;
        const double fraction = double(drawn) / double(image->pixels().size());
        std::printf("stability %s %s: drawn fraction %.3g\n", GetParam().name().c_str(), what.c_str(), fraction);
        EXPECT_GE(fraction, min_fraction) << what;
    }

private:
    /// Largest deviation of any RGB channel from the constant-medium closed form over the image. With
    /// footprint_only, pixels whose footprint (the rays at +-1/4 pixel) straddles the box's silhouette are left out:
    /// a rasteriser's fill rule decides those (a centre exactly on a slice's right or top edge is not drawn), where
    /// the CPU's closed box includes them.
    static double closed_form_error(const Scene& scene, const Image& image, glm::dvec3 colour, double alpha,
                                    bool footprint_only) {
        const CameraRays rays(resolve_camera(scene), scene.image.width, scene.image.height);
        glm::dvec3 lo = scene.volume->bounds_min(), hi = scene.volume->bounds_max();
        // A cut (crop box, clip planes): the crop narrows the box, each plane is a half-space the chord must lie in.
        if (scene.cut.crop) {
            lo = glm::max(lo, scene.cut.crop->min);
            hi = glm::min(hi, scene.cut.crop->max);
        }
        std::vector<test::KeptHalfSpace> planes;
        for (const ClipPlane& plane : scene.cut.clip_planes)
            planes.push_back({plane.point, plane.normal});
        const auto chord_length = [&](glm::dvec3 origin, glm::dvec3 direction, glm::dvec3 box_lo, glm::dvec3 box_hi) {
            return test::cut_chord_length(origin, direction, box_lo, box_hi, planes);
        };
        const auto hits = [&](double x, double y) {
            const Ray ray = rays.ray(x, y);
            return chord_length(ray.origin, ray.direction, lo, hi) > 0.0;
        };
        double worst = 0.0;
        for (int y = 0; y < image.height(); ++y)
            for (int x = 0; x < image.width(); ++x) {
                if (footprint_only) {
                    const bool centre = hits(x + 0.25, y + 0.25);
                    if (hits(x + 0.75, y + 0.25) != centre || hits(x + 0.25, y + 0.75) != centre ||
                        hits(x + 0.75, y + 0.75) != centre)
                        continue;
                }
                const Ray ray = rays.pixel_ray(x, y);
                const double chord = chord_length(ray.origin, ray.direction, lo, hi);
                const double transmittance =
                    alpha >= 1.0 ? (chord > 0.0 ? 0.0 : 1.0)
                                 : std::pow(1.0 - alpha, chord / scene.transfer_function.opacity_unit_distance);
                const glm::dvec3 expected = colour * (1.0 - transmittance) + scene.image.background * transmittance;
                for (int c = 0; c < 3; ++c)
                    worst = std::max(worst, std::abs(image.at(x, y)[c] - expected[c]));
            }
        return worst;
    }

#if VOLREN_WITH_GL
    GlContext* context_ = nullptr;
#endif
};

const glm::dvec3 orange{0.9, 0.5, 0.1};

Scene constant_scene(glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin, double alpha, glm::dvec3 colour = orange) {
    Scene scene;
    GeneratorOptions options;
    options.dims = dims;
    options.spacing = spacing;
    options.origin = origin;
    options.value = 100.0;
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, colour, alpha}, {255.0, colour, alpha}};
    scene.sampling.early_termination = 1.0;
    scene.image = {16, 12, {0.2, 0.4, 0.9}};
    return scene;
}

Camera ortho(glm::dvec3 position, glm::dvec3 look_at, glm::dvec3 up, double height) {
    return test::orthographic_camera(position, look_at, height, up);
}

Camera perspective(glm::dvec3 position, glm::dvec3 look_at, glm::dvec3 up, double fov_y) {
    Camera camera;
    camera.projection = Projection::perspective;
    camera.position = position;
    camera.look_at = look_at;
    camera.up = up;
    camera.fov_y = fov_y;
    return camera;
}

// ---- Geometry -------------------------------------------------------------------------------------------------

TEST_P(Stability, RaysExactlyParallelToAndOnFaces) {
    // 8 x 8 pixels of an 8-wide orthographic view centred on x = 3.5: the pixel centres sit exactly on x = 0 and
    // x = 7 (the faces) and every integer in between; rays along -z.
    Scene scene = constant_scene({8, 8, 8}, {1, 1, 1}, {0, 0, 0}, 0.05);
    scene.image = {8, 8, {0.2, 0.4, 0.9}};
    scene.camera = ortho({3.5, 3.5, 50.0}, {3.5, 3.5, 0.0}, {0, 1, 0}, 8.0);
    expect_constant_medium("parallel to faces", scene, {orange, 0.05});
}

TEST_P(Stability, RaysGrazingAnEdgeAndACorner) {
    // A 45-degree view in the xy plane whose middle pixel column passes exactly through the edge x = y = 0 line's
    // neighbourhood, and a view down the body diagonal through two corners.
    Scene scene = constant_scene({8, 8, 8}, {1, 1, 1}, {0, 0, 0}, 0.05);
    scene.camera = ortho({-20.0, -20.0, 3.5}, {0.0, 0.0, 3.5}, {0, 0, 1}, 12.0);
    expect_constant_medium("grazing an edge", scene, {orange, 0.05});
    scene.camera = ortho({-20.0, -20.0, -20.0}, {0.0, 0.0, 0.0}, {0, 0, 1}, 16.0);
    expect_constant_medium("through a corner", scene, {orange, 0.05});
}

TEST_P(Stability, CameraOnAFaceAndInsideTheVolume) {
    Scene scene = constant_scene({9, 9, 9}, {1, 1, 1}, {0, 0, 0}, 0.05);
    const double perspective_bound = GetParam().renderer == std::string("gl2d") ? gl2d_perspective : gl3d_perspective;
    scene.camera = perspective({4.0, 0.0, 4.0}, {4.0, 8.0, 4.0}, {0, 0, 1}, 60.0);
    expect_constant_medium("camera on a face", scene, {orange, 0.05, perspective_bound});
    scene.camera = perspective({4.0, 3.0, 4.5}, {8.0, 8.0, 4.5}, {0, 0, 1}, 90.0);
    expect_constant_medium("camera inside", scene, {orange, 0.05, perspective_bound});
    scene.camera = ortho({4.0, 4.0, 4.0}, {4.0, 4.0, 0.0}, {0, 1, 0}, 6.0);
    expect_constant_medium("orthographic plane inside", scene, {orange, 0.05});
}

TEST_P(Stability, ViewsAtExactAnglesAndEitherSideOfTheStackSwitch) {
    Scene scene = constant_scene({10, 8, 6}, {1, 1, 1}, {0, 0, 0}, 0.05);
    for (double azimuth : {0.0, 45.0, 90.0, 44.999, 45.001, 180.0, 270.0})
        for (double elevation : {0.0, 45.0, 90.0, -90.0}) {
            scene.camera = OrbitView{azimuth, elevation, 1.0};
            expect_constant_medium("azimuth " + std::to_string(azimuth) + " elevation " + std::to_string(elevation),
                                   scene, {orange, 0.05});
        }
}

// ---- Cropping and clipping (issue 18) -------------------------------------------------------------------------

TEST_P(Stability, CroppedAndCutByObliquePlanes) {
    // A constant medium cropped to a sub-box and cut by two oblique planes, seen from an oblique orthographic view,
    // a perspective camera and along an axis with a plane exactly parallel to the rays: the closed form over the
    // chord inside the cut (computed independently in world space, support/chord_length.h). The lattice stays
    // the uncut one, so the partial segments at each cut carry the exact remainder, as at the faces.
    Scene scene = constant_scene({12, 10, 9}, {1.0, 1.2, 0.9}, {-2, 1, 0.5}, 0.08);
    scene.image = {24, 20, {0.2, 0.4, 0.9}};
    scene.cut.crop = CropBox{{-0.7, 2.3, 1.1}, {7.9, 9.6, 7.3}};
    scene.cut.clip_planes = {{{3.0, 6.0, 4.0}, glm::normalize(glm::dvec3(0.6, -0.5, 0.62))},
                             {{1.0, 4.0, 3.0}, glm::normalize(glm::dvec3(-0.3, 0.2, -0.93))}};
    scene.camera = OrbitView{33.0, 21.0, 1.0};
    expect_constant_medium("cropped and cut, oblique view", scene, {orange, 0.08});
    scene.sampling.jitter = true;
    expect_constant_medium("cropped and cut, jittered", scene, {orange, 0.08});
    scene.sampling.jitter = false;
    const double perspective_bound = GetParam().renderer == std::string("gl2d") ? gl2d_perspective : gl3d_perspective;
    scene.camera = perspective({14.0, -9.0, 12.0}, {3.0, 6.0, 4.0}, {0, 0, 1}, 40.0);
    expect_constant_medium("cropped and cut, perspective", scene, {orange, 0.08, perspective_bound});
    // Rays along -z with a plane whose normal is along x: parallel to it, kept or dropped whole.
    scene.cut.clip_planes = {{{3.0, 6.0, 4.0}, {1.0, 0.0, 0.0}}};
    scene.camera = ortho({3.0, 6.0, 40.0}, {3.0, 6.0, 0.0}, {0, 1, 0}, 12.0);
    expect_constant_medium("cut parallel to the rays", scene, {orange, 0.08});
    // Opaque: the medium's colour wherever the cut leaves any of it, the background elsewhere.
    scene.camera = OrbitView{33.0, 21.0, 1.0};
    scene.transfer_function.points = {{0.0, orange, 1.0}, {255.0, orange, 1.0}};
    expect_constant_medium("cut, opaque", scene, {orange, 1.0});
}

TEST_P(Stability, GradientOpacityScalesAConstantMediumsExtinction) {
    // Gradient opacity (issue 18 item 3) on a constant medium: central differences of a constant are 0 everywhere
    // (the border replicated), so every sample's factor is g(0), and the medium is one whose extinction is g(0)
    // times the transfer function's: opacity 1 - (1 - alpha)^g(0) per opacity unit distance (gradient_opacity.h),
    // whatever the step. Against the chord's closed form, as any constant medium; oblique and perspective, cut.
    Scene scene = constant_scene({12, 10, 9}, {1.0, 1.2, 0.9}, {-2, 1, 0.5}, 0.3);
    scene.camera = OrbitView{33.0, 21.0, 1.0};
    scene.gradient_opacity = GradientOpacity{{{0.0, 0.4}, {5.0, 1.0}}};
    const double modulated = 1.0 - std::pow(1.0 - 0.3, 0.4);
    expect_constant_medium("gradient opacity 0.4", scene, {orange, modulated});
    scene.sampling.step = 0.37;  // the law is the step's: another step, the same medium
    expect_constant_medium("gradient opacity 0.4, step 0.37", scene, {orange, modulated});
    scene.sampling.step = 0.5;
    scene.cut.clip_planes = {{{3.0, 6.0, 4.0}, glm::normalize(glm::dvec3(0.6, -0.5, 0.62))}};
    const double perspective_bound = GetParam().renderer == std::string("gl2d") ? gl2d_perspective : gl3d_perspective;
    scene.camera = perspective({14.0, -9.0, 12.0}, {3.0, 6.0, 4.0}, {0, 0, 1}, 40.0);
    expect_constant_medium("gradient opacity, cut, perspective", scene, {orange, modulated, perspective_bound});
    // A factor of 0 at a zero gradient: a homogeneous medium vanishes, the background everywhere.
    scene.cut.clip_planes.clear();
    scene.camera = OrbitView{33.0, 21.0, 1.0};
    scene.gradient_opacity = GradientOpacity{{{0.0, 0.0}, {5.0, 1.0}}};
    expect_constant_medium("gradient opacity 0", scene, {orange, 0.0});
    // An opaque medium stays opaque under any factor above 0 (1 - 0^g = 1).
    scene.transfer_function.points = {{0.0, orange, 1.0}, {255.0, orange, 1.0}};
    scene.gradient_opacity = GradientOpacity{{{0.0, 0.01}}};
    expect_constant_medium("opaque, gradient opacity 0.01", scene, {orange, 1.0});
}

// ---- Dims, spacing, origin ---------------------------------------------------------------------------------

TEST_P(Stability, DegenerateDims) {
    for (glm::ivec3 dims :
         {glm::ivec3(1, 1, 1), glm::ivec3(1, 9, 9), glm::ivec3(2, 2, 2), glm::ivec3(9, 9, 1), glm::ivec3(9, 1, 9)}) {
        Scene scene = constant_scene(dims, {1, 1, 1}, {0, 0, 0}, 0.3);
        scene.camera = OrbitView{30.0, 20.0, 1.0};
        expect_constant_medium(
            "dims " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z), scene,
            {orange, 0.3});
    }
}

TEST_P(Stability, ExtremeSpacingAndAFarOrigin) {
    Scene scene = constant_scene({12, 10, 8}, {0.01, 1.0, 10.0}, {0, 0, 0}, 0.05);
    scene.transfer_function.opacity_unit_distance = 5.0;
    scene.sampling.step = 10.0;  // in units of the 0.01 spacing: 0.1 world units
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    expect_constant_medium("spacing 0.01 x 1 x 10", scene, {orange, 0.05});
    Scene far = constant_scene({10, 10, 10}, {1, 1, 1}, {1e6, -1e6, 1e6}, 0.05);
    far.camera = OrbitView{30.0, 20.0, 1.0};
    expect_constant_medium("origin 1e6", far, {orange, 0.05});
}

// ---- Values ---------------------------------------------------------------------------------------------------

TEST_P(Stability, ValueRanges) {
    // Varied data under Phong shading: no closed form; finite, and drawn.
    // uint16 data using only 0..3.
    Scene scene;
    auto small = std::make_shared<Volume>(glm::ivec3(8, 8, 8), ScalarType::uint16);
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i)
                small->set_value(i, j, k, (i + j + k) % 4);
    scene.volume = small;
    scene.transfer_function.points = {{0, {0, 0, 0}, 0}, {2, {1, 0.5, 0}, 0.3}, {3, {1, 1, 1}, 0.9}};
    scene.shading = PhongShading{};
    scene.image = {16, 12, {0.1, 0.1, 0.1}};
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    // Drawn on 0.36 to 0.40 of the pixels by every configuration; a blank image gives 0.
    expect_drawn("uint16 0..3", scene, 0.25);
    // float32 spanning 1e-30..1e30, with NaN and Inf voxels.
    auto wide = std::make_shared<Volume>(glm::ivec3(8, 8, 8), ScalarType::float32);
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) {
                double v = std::pow(10.0, -30.0 + 60.0 * i / 7.0);
                if (j == 3 && k == 3) v = std::numeric_limits<double>::quiet_NaN();
                if (j == 5 && k == 2) v = std::numeric_limits<double>::infinity();
                if (j == 1 && k == 6) v = -std::numeric_limits<double>::infinity();
                wide->set_value(i, j, k, v);
            }
    scene.volume = wide;
    scene.transfer_function.points = {{0, {0, 0, 1}, 0.1}, {1e29, {1, 0, 0}, 0.5}, {1e30, {1, 1, 1}, 1.0}};
    expect_drawn("float 1e-30..1e30 with NaN/Inf", scene, 0.25);  // drawn on 0.35 to 0.43 of the pixels
}

// ---- Sampling and transfer functions ---------------------------------------------------------------------------

TEST_P(Stability, ExtremeStepsAndOpacityUnitDistances) {
    Scene scene = constant_scene({5, 5, 5}, {1, 1, 1}, {0, 0, 0}, 0.05);
    scene.image = {6, 5, {0.2, 0.4, 0.9}};
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    for (double step : {1e-4, 1e-2, 100.0}) {
        scene.sampling.step = step;
        // A step of 100 voxels leaves one (shortened) segment per ray: still the exact chord on the CPU and glray;
        // a slicer's one slab stands for 100 voxels (one_slice allows it). At 1e-4 and 1e-2 voxel gl3d blends up to
        // 87,000 and 870 slices into float32, whose rounding adds up: measured 1.3e-3 and 5.7e-4 on llvmpipe
        // (docs/testing.md); 0.002 bounds both, far below a blank image's error (0.5).
        // (gl2d's slices are the voxel planes whatever the step: one_slice.)
        const std::optional<double> slicer_bound =
            step < 1.0 && GetParam().renderer == std::string("gl3d") ? std::optional<double>(0.002) : std::nullopt;
        expect_constant_medium("step " + std::to_string(step), scene, {orange, 0.05, slicer_bound});
    }
    scene.sampling.step = 0.5;
    for (double unit : {1e-6, 1e6}) {
        scene.transfer_function.opacity_unit_distance = unit;
        expect_constant_medium("opacity_unit_distance " + std::to_string(unit), scene, {orange, 0.05});
    }
}

TEST_P(Stability, OpacityExactlyZeroAndOne) {
    for (double alpha : {0.0, 1.0}) {
        Scene scene = constant_scene({6, 6, 6}, {1, 1, 1}, {0, 0, 0}, alpha);
        scene.camera = OrbitView{30.0, 20.0, 1.0};
        // Alpha 0: exactly the background, shaded or not. Alpha 1: the medium's colour on every covered pixel,
        // lit as a zero gradient when shaded (a constant volume).
        scene.shading = PhongShading{};
        expect_constant_medium("alpha " + std::to_string(alpha) + " shaded", scene,
                               {lit_by_zero_gradient(orange, *scene.shading), alpha});
        scene.shading.reset();
        expect_constant_medium("alpha " + std::to_string(alpha), scene, {orange, alpha});
    }
}

TEST_P(Stability, StepPointsAndPointsOutsideTheDataRange) {
    Scene scene;
    GeneratorOptions options;
    options.dims = {16, 16, 16};
    scene.volume = std::make_shared<const Volume>(generate("sphere", options));
    scene.transfer_function.points = {
        {-1000, {1, 0, 0}, 0.0}, {128, {1, 0, 0}, 0.0}, {128, {1, 1, 1}, 0.7}, {5000, {0, 0, 1}, 1.0}};
    scene.shading = PhongShading{};
    scene.image = {16, 12, {0.1, 0.1, 0.1}};
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    // A shaded sphere behind a step: no closed form; finite, and drawn.
    expect_drawn("step at 128, points outside", scene, 0.08);  // drawn on 0.125 to 0.167 of the pixels
    // Entirely above the data: the function is constant below its first point (transfer_function.h), so every
    // voxel, the sphere's zeros included, is white at alpha 0.5: a constant medium filling the box (unshaded, as the
    // sphere's gradients would change the colour).
    scene.transfer_function.points = {{300, {1, 1, 1}, 0.5}, {400, {1, 1, 1}, 0.9}};
    scene.shading.reset();
    scene.sampling.early_termination = 1.0;  // the closed form is the whole integral
    expect_constant_medium("all points above the data", scene, {glm::dvec3(1.0), 0.5});
}

TEST_P(Stability, ZeroGradientsAndPreintegrationEdgeCases) {
    // A constant volume: zero gradients everywhere, and every pre-integrated segment has front == back.
    Scene scene = constant_scene({8, 8, 8}, {1, 1, 1}, {0, 0, 0}, 0.05);
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    expect_constant_medium("front == back", scene, {orange, 0.05});
    scene.shading = PhongShading{};
    const glm::dvec3 lit = lit_by_zero_gradient(orange, *scene.shading);
    expect_constant_medium("phong on zero gradients", scene, {lit, 0.05});
    // transfer_function_2d.h: an isovalue contour gives alpha_v exactly at f_v under a zero gradient, so the
    // contour at the volume's value is a constant white medium of alpha 0.5, lit as a zero gradient.
    scene.transfer_function_2d = IsovalueContours{{{100.0, {1, 1, 1}, 0.5, 1.0}}};
    expect_constant_medium("isovalue contour at the value with zero gradients", scene,
                           {lit_by_zero_gradient(glm::dvec3(1.0), *scene.shading), 0.5});
    // Region boundaries scale the opacity by |grad f| / max |grad f|, which is 0 when the largest gradient is 0:
    // nothing is drawn, the background exactly.
    scene.transfer_function_2d = RegionBoundaries{{{0.0, {1, 0, 0}, 0.2}, {200.0, {0, 1, 0}, 0.9}}};
    expect_constant_medium("region boundaries with zero gradients", scene, {lit, 0.0});
    // A transfer function spike one table entry wide on a ramp, crossed once by every ray along x. Its optical depth
    // has a closed form: the opacity rises linearly 0 -> 1 -> 0 over 127.50 .. 127.52, the ramp climbs 255/31 per
    // world unit, and the integral of -ln(1 - u) over [0, 1] is 1, so tau = 2 * 0.01 * 31/255 = 0.00243. The red
    // channel is 1 all along the spike: red = 1 - exp(-tau), whatever the colour's mix (background black).
    // Pre-integration integrates the segment: held to 0.005, issue 14's target for it on spikes between table
    // entries (today's nearest-entry table misses this spike, error 0.0024). Post-classification samples the spike
    // or not by chance (a sample within 0.01 of 127.51 gets opacity near 1): only finite and in [0,1].
    Scene spike;
    GeneratorOptions options;
    options.dims = {32, 8, 8};
    options.type = ScalarType::float32;
    spike.volume = std::make_shared<const Volume>(generate("ramp", options));
    spike.transfer_function.points = {
        {0, {1, 1, 1}, 0}, {127.5, {1, 1, 1}, 0}, {127.51, {1, 0.2, 0.1}, 1.0}, {127.52, {1, 1, 1}, 0}};
    spike.preintegration.resolution = 64;
    spike.sampling.early_termination = 1.0;
    spike.image = {12, 8, {0, 0, 0}};
    spike.camera = OrbitView{90.0, 0.0, 1.0};
    const std::optional<Image> image = render(spike);
    ASSERT_TRUE(image);
    EXPECT_TRUE(finite_unit(*image)) << "one-entry spike";
    if (GetParam().classification != Classification::preintegrated) return;
    const double red = 1.0 - std::exp(-2.0 * 0.01 * 31.0 / 255.0);
    const CameraRays rays(resolve_camera(spike), spike.image.width, spike.image.height);
    double worst = 0.0;
    int crossing = 0;
    for (int y = 0; y < image->height(); ++y)
        for (int x = 0; x < image->width(); ++x) {
            const Ray ray = rays.pixel_ray(x, y);
            // Rays that cross the whole ramp: a chord of the box's full x extent.
            const double chord =
                chord_length(ray.origin, ray.direction, spike.volume->bounds_min(), spike.volume->bounds_max());
            if (chord < 31.0 - 1e-9) continue;
            ++crossing;
            worst = std::max(worst, std::abs(image->at(x, y).r - red));
        }
    std::printf("stability %s one-entry spike: red error %.3g over %d pixels\n", GetParam().name().c_str(), worst,
                crossing);
    EXPECT_GT(crossing, 0);
    EXPECT_LE(worst, 0.005) << "one-entry spike, pre-integrated";
}

// ---- Accumulation -----------------------------------------------------------------------------------------------

TEST_P(Stability, TenThousandFaintSamplesMatchTheClosedForm) {
    // 10,000 samples of opacity 1e-4 each: 1 - (1 - 1e-4)^10000 = 0.632139. The CPU and glray composite in float;
    // their accumulated error over 10,000 samples is stated by this bound, 1e-5.
    Scene scene;
    GeneratorOptions options;
    options.dims = {2, 2, 1001};
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, {1, 1, 1}, 1e-4}};
    scene.transfer_function.opacity_unit_distance = 0.1;
    scene.sampling = {0.1, 1.0, true, false};
    scene.image = {1, 1, {0, 0, 0}};
    scene.camera = ortho({0.5, 0.5, 5000.0}, {0.5, 0.5, 0.0}, {0, 1, 0}, 0.5);
    const double expected = 1.0 - std::pow(1.0 - 1e-4, 10000.0);
    const Configuration& configuration = GetParam();
    if (configuration.slicer()) {
        // The slicers blend into the framebuffer: float32 is held to one slice; rgba8 loses every slice
        // (1e-4 * 255 rounds to 0) and is measured and recorded only (docs/gl-backend.md).
        for (auto format : {GlOptions::Framebuffer::rgba8, GlOptions::Framebuffer::rgba32f}) {
            scene.gl.framebuffer = format;
            const Image image = *render(scene);
            const double error = std::abs(image.at(0, 0).r - expected);
            std::printf("stability %s accumulation %s: error %.3g\n", configuration.name().c_str(),
                        std::string(to_string(format)).c_str(), error);
            RecordProperty(configuration.name() + "_error_" + std::string(to_string(format)), std::to_string(error));
            EXPECT_TRUE(finite_unit(image));
            if (format == GlOptions::Framebuffer::rgba32f) {
                EXPECT_LE(error, one_slice(scene, configuration.renderer, glm::dvec3(1.0), 1e-4));
            }
        }
        return;
    }
    RenderStats stats;
    const Image image = *render(scene, &stats);
    EXPECT_EQ(stats.samples, 10000u);
    EXPECT_NEAR(image.at(0, 0).r, expected, 1e-5);
    EXPECT_NEAR(image.at(0, 0).a, expected, 1e-5);
    RecordProperty(configuration.name() + "_error", std::to_string(std::abs(image.at(0, 0).r - expected)));
}

INSTANTIATE_TEST_SUITE_P(Configurations, Stability, ::testing::ValuesIn(configurations),
                         [](const auto& info) { return info.param.name(); });

}  // namespace
}  // namespace volren
