// VTK's blend modes (issue 18, the `optics` key): minimum, average and additive intensity and isosurfaces, against
// closed forms computed here from the test's own pixel rays (support/pixel_ray.h) and chords
// (support/chord_length.h), on a float volume linear in position, v = g . x + v0, which every reconstruction filter
// but the smoothing B-spline reproduces exactly (so that the only error left is the renderer's own):
//  - minimum_intensity: the ramp rises along the view, so the smallest value on a chord is at its entry, where the
//    lattice's first point lies (no jitter): exact; maximum_intensity's largest is within one step of the exit;
//  - average_intensity: the mean of a linear function over a chord is its value at the chord's middle, which the
//    trapezoidal rule per segment gives exactly;
//  - additive: with a constant opacity a the integral of a (v - min) / (max - min) over the chord is a times the
//    middle's normalised value times the chord over the unit distance; with a sloped opacity, a brute-force
//    integral by 20000 midpoint steps;
//  - isosurface: the first crossing of a value on a ramp is a plane, whose hit depth along each ray is exact, held
//    to 1e-3 voxel; two values composite front to back; the distance field of a sphere, against the ray-sphere
//    intersection within the interpolation bound of trilinear reconstruction (below).
// The classified pixel is read through a grey transfer function equal to the normalised value: the one further
// error is the table's nearest-entry quantisation, half an entry.

#include <volren/cpu/raycaster.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "support/chord_length.h"
#include "support/pixel_ray.h"

#include <volren/core/classification_table.h>
#include <volren/core/error.h>
#include <volren/core/scene_file.h>
#if VOLREN_WITH_GL
#include "support/gl_context_test.h"
#endif

namespace volren {
namespace {

constexpr glm::ivec3 dims{24, 20, 16};
const glm::dvec3 gradient_per_voxel{3.0, 2.0, 1.5};  // v = g . x + 10: 10 .. 10 + 69 + 38 + 22.5
constexpr double v0 = 10.0;

double ramp(const glm::dvec3& x) {
    return glm::dot(gradient_per_voxel, x) + v0;
}

std::shared_ptr<const Volume> ramp_volume() {
    auto volume = std::make_shared<Volume>(dims, ScalarType::float32);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i)
                volume->set_value(i, j, k, ramp(glm::dvec3(i, j, k)));
    return volume;
}

const double value_min = v0, value_max = ramp(glm::dvec3(dims - 1));

/// The grey transfer function rgb = alpha = ... of the normalised value (alpha 1 unless given).
TransferFunction1D grey_ramp(double alpha = 1.0) {
    TransferFunction1D function;
    function.points = {{value_min, {0, 0, 0}, alpha}, {value_max, {1, 1, 1}, alpha}};
    return function;
}

double normalised(double v) {
    return std::clamp((v - value_min) / (value_max - value_min), 0.0, 1.0);
}

/// Half a table entry of the normalised value: the tables look the nearest entry up.
double half_entry() {
    return 0.5 / double(ClassificationTable::recommended_entries(value_min, value_max, false) - 1);
}

Scene ramp_scene(Optics optics) {
    Scene scene;
    scene.volume = ramp_volume();
    scene.transfer_function = grey_ramp();
    scene.optics = optics;
    scene.sampling.step = 0.5;
    scene.image = {20, 16, {0.0, 0.0, 0.0}};
    // Looking along +g (the ramp rises along every ray), orthographically, the whole box in view.
    const glm::dvec3 centre = 0.5 * glm::dvec3(dims - 1);
    scene.camera = test::orthographic_camera(centre - 60.0 * glm::normalize(gradient_per_voxel), centre, 34.0,
                                             glm::dvec3(0.0, 0.0, 1.0));
    return scene;
}

struct Chord {
    glm::dvec3 entry, exit;
    double t_entry, t_exit;
    bool hit;
};
Chord chord(const Scene& scene, int x, int y) {
    const test::PixelRay ray =
        test::pixel_ray(std::get<Camera>(scene.camera), scene.image.width, scene.image.height, x, y);
    const glm::dvec3 lo(0.0), hi(dims - 1);
    double t0 = 0.0, t1 = 1e300;
    for (int axis = 0; axis < 3; ++axis) {
        const double a = (lo[axis] - ray.origin[axis]) / ray.direction[axis];
        const double b = (hi[axis] - ray.origin[axis]) / ray.direction[axis];
        t0 = std::max(t0, std::min(a, b));
        t1 = std::min(t1, std::max(a, b));
    }
    // Rays grazing the box (a chord under a hundredth of a voxel) are left out: rounding decides whether they hit.
    return {ray.origin + ray.direction * t0, ray.origin + ray.direction * t1, t0, t1, t1 - t0 > 1e-2};
}

/// Largest |pixel - expected(chord)| (grey, red channel) over the pixels whose rays hit the box.
/// min_chord: the slicers are compared only where a ray crosses a few slices (a ray clipping a corner between two of
/// them gets no fragment at all).
template <class Expected>
double worst_error(const Scene& scene, const Image& image, const Expected& expected, int& compared,
                   double min_chord = 0.0) {
    double worst = 0.0;
    compared = 0;
    for (int y = 0; y < scene.image.height; ++y)
        for (int x = 0; x < scene.image.width; ++x) {
            const Chord c = chord(scene, x, y);
            if (!c.hit || c.t_exit - c.t_entry < min_chord) continue;
            ++compared;
            worst = std::max(worst, std::abs(double(image.at(x, y).r) - expected(c)));
        }
    return worst;
}

/// Two isosurfaces on the ramp, red at 30 (alpha 0.5) given after green at 70 (alpha 0.25): where a ray crosses
/// both, red over green over black, whatever order the values are given in; within tolerance (float rounding).
template <class Render>
void expect_two_isosurfaces(Scene scene, const Render& render, double tolerance) {
    scene.optics = Optics::isosurface;
    scene.isosurfaces.values = {70.0, 30.0};
    scene.transfer_function.points = {
        {value_min, {1, 0, 0}, 0.5}, {50.0, {1, 0, 0}, 0.5}, {50.0, {0, 1, 0}, 0.25}, {value_max, {0, 1, 0}, 0.25}};
    const Image two = render(scene);
    int both = 0;
    for (int y = 0; y < scene.image.height; ++y)
        for (int x = 0; x < scene.image.width; ++x) {
            const Chord c = chord(scene, x, y);
            if (!c.hit || !(ramp(c.entry) < 29.0 && ramp(c.exit) > 71.0)) continue;
            ++both;
            EXPECT_NEAR(two.at(x, y).r, 0.5, tolerance);
            EXPECT_NEAR(two.at(x, y).g, 0.5 * 0.25, tolerance);
            EXPECT_NEAR(two.at(x, y).a, 0.5 + 0.5 * 0.25, tolerance);
        }
    EXPECT_GT(both, 10);  // 19 rays cross both values clearly
}

TEST(BlendModes, MinimumAndMaximumIntensityOfARamp) {
    Scene scene = ramp_scene(Optics::minimum_intensity);
    const Image minimum = render_cpu(scene);
    int compared = 0;
    // The pixel: the grey of the smallest value, times alpha 1, over black.
    const double error = worst_error(
        scene, minimum, [](const Chord& c) { return normalised(ramp(c.entry)); }, compared);
    EXPECT_GT(compared, 100);  // the box covers 128 of the 320 pixels
    EXPECT_LE(error, half_entry() + 1e-5) << "the entry's value, up to the table's half entry";
    scene.optics = Optics::maximum_intensity;
    const Image maximum = render_cpu(scene);
    // The last lattice point lies within one step (0.5 voxel) of the exit: |g| * 0.5 below its value at most.
    const double one_step = glm::length(gradient_per_voxel) * 0.5 / (value_max - value_min);
    const double max_error = worst_error(
        scene, maximum, [](const Chord& c) { return normalised(ramp(c.exit)); }, compared);
    EXPECT_LE(max_error, one_step + half_entry() + 1e-5);
    std::printf("minimum: error %.3g (bound %.3g); maximum: %.3g (bound %.3g)\n", error, half_entry(), max_error,
                one_step + half_entry());
}

TEST(BlendModes, AverageIntensityOfARampIsItsValueAtTheChordsMiddle) {
    Scene scene = ramp_scene(Optics::average_intensity);
    for (const bool jitter : {false, true}) {
        scene.sampling.jitter = jitter;
        const Image image = render_cpu(scene);
        int compared = 0;
        const double error = worst_error(
            scene, image, [](const Chord& c) { return normalised(ramp(0.5 * (c.entry + c.exit))); }, compared);
        EXPECT_GT(compared, 100);  // the box covers 128 of the 320 pixels
        EXPECT_LE(error, half_entry() + 1e-5) << (jitter ? "jittered" : "");
        std::printf("average (jitter %d): error %.3g (bound %.3g)\n", int(jitter), error, half_entry());
    }
    // Only values within [40, 90]: the mean over the part of the chord inside that band, whose ends are found to
    // within a step (a segment counts when both its ends are in the range): bounded by the value's change over a
    // step, |g| * 0.5.
    scene.sampling.jitter = false;
    scene.average_range = AverageIntensityRange{40.0, 90.0};
    const Image banded = render_cpu(scene);
    double worst = 0.0;
    int compared = 0;
    for (int y = 0; y < scene.image.height; ++y)
        for (int x = 0; x < scene.image.width; ++x) {
            const Chord c = chord(scene, x, y);
            if (!c.hit) continue;
            const double a = ramp(c.entry), b = ramp(c.exit);  // a < b: the ramp rises along the ray
            const double lo = std::max(a, 40.0), hi = std::min(b, 90.0);
            if (!(hi - lo > 2.0 * glm::length(gradient_per_voxel))) continue;  // the band spans several steps
            ++compared;
            worst = std::max(worst, std::abs(double(banded.at(x, y).r) - normalised(0.5 * (lo + hi))));
        }
    EXPECT_GT(compared, 50);
    const double step_bound = glm::length(gradient_per_voxel) * 0.5 / (value_max - value_min);
    EXPECT_LE(worst, step_bound + half_entry());
    std::printf("average in [40, 90]: error %.3g (bound %.3g)\n", worst, step_bound + half_entry());
}

TEST(BlendModes, AdditiveIsTheIntegralOfValueTimesOpacity) {
    Scene scene = ramp_scene(Optics::additive);
    scene.transfer_function = grey_ramp(0.01);
    scene.transfer_function.opacity_unit_distance = 2.0;
    const Image image = render_cpu(scene);
    int compared = 0;
    // Constant opacity: 0.01 x normalised value at the middle x chord / 2 (exact under the trapezoidal rule).
    const double error = worst_error(
        scene, image,
        [](const Chord& c) { return 0.01 * normalised(ramp(0.5 * (c.entry + c.exit))) * (c.t_exit - c.t_entry) / 2.0; },
        compared);
    EXPECT_GT(compared, 100);  // the box covers 128 of the 320 pixels
    // The integrand's table look-up is off by up to half an entry of value, times the opacity and the path
    // (at most the box's diagonal, 35 voxels, over the unit 2).
    const double bound = 0.01 * half_entry() * 35.0 / 2.0 + 1e-5;
    EXPECT_LE(error, bound);
    std::printf("additive, constant opacity: error %.3g (bound %.3g)\n", error, bound);
    // An opacity rising with the value, 0 at the minimum to 0.02 at the maximum: the integrand is quadratic along the
    // ray, against a brute-force midpoint sum of 20000 steps per ray. The trapezoidal rule's error over a chord is
    // L h^2 max|f''| / 12 with f'' = 2 * 0.02 * (|g| / range)^2 in normalised units.
    scene.transfer_function.points = {{value_min, {0, 0, 0}, 0.0}, {value_max, {1, 1, 1}, 0.02}};
    const Image sloped = render_cpu(scene);
    double worst = 0.0;
    for (int y = 0; y < scene.image.height; ++y)
        for (int x = 0; x < scene.image.width; ++x) {
            const Chord c = chord(scene, x, y);
            if (!c.hit) continue;
            double sum = 0.0;
            constexpr int steps = 20000;
            for (int n = 0; n < steps; ++n) {
                const double u = normalised(ramp(c.entry + (c.exit - c.entry) * ((n + 0.5) / steps)));
                sum += u * (0.02 * u);
            }
            const double expected = sum / steps * (c.t_exit - c.t_entry) / 2.0;
            worst = std::max(worst, std::abs(double(sloped.at(x, y).r) - expected));
        }
    const double slope = glm::length(gradient_per_voxel) / (value_max - value_min);
    const double trapezoid = 35.0 * 0.25 * (2.0 * 0.02 * slope * slope) / 12.0 / 2.0;
    const double sloped_bound = trapezoid + 0.02 * 2.0 * half_entry() * 35.0 / 2.0 + 1e-5;
    EXPECT_LE(worst, sloped_bound);
    std::printf("additive, sloped opacity: error %.3g (bound %.3g)\n", worst, sloped_bound);
}

TEST(BlendModes, IsosurfaceHitsAreExactOnARampAndComposite) {
    Scene scene = ramp_scene(Optics::isosurface);
    const double iso = 47.3;
    scene.isosurfaces.values = {iso};
    scene.transfer_function.points = {{value_min, {0.2, 0.6, 1.0}, 0.5}, {value_max, {0.2, 0.6, 1.0}, 0.5}};
    // Trilinear reproduces the ramp exactly everywhere (the cubics only away from the faces, where they clamp; nearest
    // not at all), with and without jitter.
    for (const bool jitter : {false, true}) {
        const Filter filter = Filter::trilinear;
        scene.sampling.jitter = jitter;
        scene.filter = filter;
        std::vector<float> depth;
        RenderOptions options;
        options.depth = &depth;
        const CpuRaycaster raycaster(scene);
        const Image image = raycaster.render(resolve_camera(scene), scene.image, options);
        ASSERT_EQ(depth.size(), image.pixels().size());
        double worst = 0.0;
        int hits = 0;
        for (int y = 0; y < scene.image.height; ++y)
            for (int x = 0; x < scene.image.width; ++x) {
                const Chord c = chord(scene, x, y);
                const double a = ramp(c.entry), b = ramp(c.exit);
                const float d = depth[std::size_t(y) * scene.image.width + x];
                if (!c.hit || !(a < iso - 0.5 && b > iso + 0.5)) continue;  // clearly crossed
                ++hits;
                // The plane g . x + v0 = iso along the ray: t = t_entry + (iso - a) / (b - a) * chord.
                const double t = c.t_entry + (iso - a) / (b - a) * (c.t_exit - c.t_entry);
                worst = std::max(worst, std::abs(double(d) - t));
                EXPECT_NEAR(image.at(x, y).r, 0.2 * 0.5, 1e-6);  // unshaded: the colour times alpha, over black
            }
        EXPECT_GT(hits, 40);  // 49 rays cross 47.3 clearly
        EXPECT_LE(worst, 1e-3) << "hit depth, world units (= voxels)";
        std::printf("isosurface %s (jitter %d): largest hit-depth error %.3g voxels over %d rays\n",
                    std::string(to_string(filter)).c_str(), int(jitter), worst, hits);
    }
    // Two values: the nearer one over the farther, front to back, whatever order they are given in.
    scene.sampling.jitter = false;
    expect_two_isosurfaces(
        scene, [](const Scene& s) { return render_cpu(s); }, 1e-6);
}

TEST(BlendModes, IsosurfaceOfASpheresDistanceField) {
    // v = |x - c| voxels; the isosurface R = 7 is the sphere. Trilinear interpolation of the distance overestimates
    // it between voxels by at most 3 h^2 / (8 (R - 1)) (each axis's lerp of a convex function whose curvature is
    // at most 1 / r, r >= R - 1 over the voxels around the surface, h = 1 voxel): the hit lies inside the true
    // sphere by at most that much along the normal (|grad v| = 1), which along a ray at angle phi to it is that
    // over cos(phi); rays within 60 degrees of the normal are held to twice it.
    const glm::ivec3 sphere_dims{20, 20, 20};
    const glm::dvec3 centre(9.5, 9.2, 9.7);
    const double radius = 7.0;
    auto volume = std::make_shared<Volume>(sphere_dims, ScalarType::float32);
    for (int k = 0; k < sphere_dims.z; ++k)
        for (int j = 0; j < sphere_dims.y; ++j)
            for (int i = 0; i < sphere_dims.x; ++i)
                volume->set_value(i, j, k, glm::length(glm::dvec3(i, j, k) - centre));
    Scene scene;
    scene.volume = volume;
    scene.optics = Optics::isosurface;
    scene.isosurfaces.values = {radius};
    scene.transfer_function.points = {{0, {1, 1, 1}, 1.0}, {40, {1, 1, 1}, 1.0}};
    scene.image = {24, 24, {0, 0, 0}};
    const glm::dvec3 forward = glm::normalize(glm::dvec3(-0.4, 0.3, -1.0));
    Camera camera = test::orthographic_camera(centre - 50.0 * forward, centre, 2.2 * radius, glm::dvec3(0, 1, 0));
    scene.camera = camera;
    std::vector<float> depth;
    RenderOptions options;
    options.depth = &depth;
    const Image image = CpuRaycaster(scene).render(camera, scene.image, options);
    double worst = 0.0;
    int hits = 0;
    for (int y = 0; y < scene.image.height; ++y)
        for (int x = 0; x < scene.image.width; ++x) {
            const test::PixelRay ray = test::pixel_ray(camera, scene.image.width, scene.image.height, x, y);
            // Ray-sphere: |o + t d - c|^2 = R^2.
            const glm::dvec3 oc = ray.origin - centre;
            const double b = glm::dot(oc, ray.direction), disc = b * b - (glm::dot(oc, oc) - radius * radius);
            if (!(disc > 0.0)) continue;
            const double t = -b - std::sqrt(disc);
            const glm::dvec3 normal = glm::normalize(ray.origin + ray.direction * t - centre);
            if (-glm::dot(normal, ray.direction) < 0.5) continue;  // beyond 60 degrees from the normal
            ++hits;
            worst = std::max(worst, std::abs(double(depth[std::size_t(y) * scene.image.width + x]) - t));
        }
    EXPECT_GT(hits, 150);
    const double bound = 2.0 * 3.0 / (8.0 * (radius - 1.0));
    EXPECT_LE(worst, bound);
    std::printf("sphere isosurface: largest depth error %.3g voxels over %d rays (bound %.3g)\n", worst, hits, bound);
}

/// A 40^3 distance field, shaded, seen obliquely: its isosurfaces are spheres, thin shells of cells that hold their
/// value among wide runs that hold none.
Scene iso_shell_scene() {
    const glm::ivec3 field_dims{40, 40, 40};
    const glm::dvec3 centre(19.3, 20.1, 19.7);
    auto volume = std::make_shared<Volume>(field_dims, ScalarType::float32);
    for (int k = 0; k < field_dims.z; ++k)
        for (int j = 0; j < field_dims.y; ++j)
            for (int i = 0; i < field_dims.x; ++i)
                volume->set_value(i, j, k, glm::length(glm::dvec3(i, j, k) - centre));
    Scene scene;
    scene.volume = volume;
    scene.optics = Optics::isosurface;
    scene.transfer_function.points = {{0, {1, 0.5, 0.2}, 0.4}, {40, {0.2, 0.5, 1}, 0.4}};
    scene.shading = PhongShading{};
    scene.image = {40, 40, {0, 0, 0}};
    scene.camera = OrbitView{25.0, 35.0, 1.0};
    return scene;
}

TEST(BlendModes, IsosurfaceSkippingAndTheEarlyEndChangeNothing) {
    // The isosurface march passes over segments whose ends lie in cells holding none of the values, and ends once
    // every value is crossed: the image and the depths must be those of marching every segment (skipping off), bit
    // for bit, for one value and for three (one of which no ray meets inside the volume), with and without
    // jitter, and the skip must happen.
    Scene scene = iso_shell_scene();
    for (const std::vector<double>& values : {std::vector<double>{14.0}, std::vector<double>{14.0, 8.0, 500.0}})
        for (const bool jitter : {false, true}) {
            scene.isosurfaces.values = values;
            scene.sampling.jitter = jitter;
            std::vector<float> skipped_depth, marched_depth;
            RenderOptions options;
            options.depth = &skipped_depth;
            RenderStats skipped_stats, marched_stats;
            scene.sampling.empty_space_skipping = true;
            const Image skipped = render_cpu(scene, options, &skipped_stats);
            scene.sampling.empty_space_skipping = false;
            options.depth = &marched_depth;
            const Image marched = render_cpu(scene, options, &marched_stats);
            EXPECT_EQ(skipped.pixels(), marched.pixels()) << values.size() << " values, jitter " << jitter;
            EXPECT_EQ(skipped_depth, marched_depth);
            EXPECT_GT(skipped_stats.samples_skipped, 0u);
            EXPECT_EQ(marched_stats.samples_skipped, 0u);
            EXPECT_LT(skipped_stats.samples, marched_stats.samples);
        }
}

TEST(BlendModes, SettingsThatDoNotApplyAreRefused) {
    Scene scene = ramp_scene(Optics::isosurface);
    scene.isosurfaces.values = {20.0};
    scene.classification = Classification::preintegrated;
    EXPECT_THROW(render_cpu(scene), Error);
    const std::string base = R"({"volume": {"generate": "sphere"}, "transfer_function": {"points": [{"value": 0}]}})";
    auto error_of = [&](const std::string& extra) {
        try {
            parse_scene(base.substr(0, base.size() - 1) + ", " + extra + "}", "s.json", {});
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(error_of(R"("optics": "isosurface")").find("isosurface: is required with optics isosurface"),
              std::string::npos);
    EXPECT_NE(error_of(R"("isosurface": {"values": [1]})").find("isosurface: applies to optics isosurface only"),
              std::string::npos);
    EXPECT_NE(error_of(R"("optics": "average_intensity", "average_intensity": {"range": [5, 1]})")
                  .find("average_intensity.range: must be finite with low <= high"),
              std::string::npos);
    EXPECT_NE(error_of(R"("optics": "additive", "classification": "pre")").find("optics: additive reads the scalar"),
              std::string::npos);
    EXPECT_NE(error_of(R"("optics": "minimum_intensity", "shadows": true)").find("shadows"), std::string::npos);
    EXPECT_NE(error_of(R"("optics": "isosurface", "isosurface": {"values": [1]}, "renderer": "gl3d")")
                  .find("optics: 'isosurface' is not available in gl3d"),
              std::string::npos);
}

// glray marches the CPU's lattice in float: the CPU's closed forms, with 1e-4 more for float positions and sums (a
// value of the ramp near 100 carries float rounding of about 1e-5; measured below 1e-5).
TEST(BlendModes, GlrayMeetsTheClosedFormsAsTheCpuDoes) {
#if VOLREN_WITH_GL
    static std::string reason;
    static const std::unique_ptr<GlContext> context = test::context_or_skip(std::nullopt, reason);
    if (!context) GTEST_SKIP() << "no OpenGL 4.5 context: " << reason;
    auto render = [&](Scene scene) {
        scene.renderer = RendererKind::glray;
        GlRenderer renderer(scene, *context);
        return renderer.render(resolve_camera(scene), scene.image, {});
    };
    int compared = 0;
    Scene scene = ramp_scene(Optics::minimum_intensity);
    const double minimum = worst_error(
        scene, render(scene), [](const Chord& c) { return normalised(ramp(c.entry)); }, compared);
    EXPECT_LE(minimum, half_entry() + 1e-4);
    EXPECT_GT(compared, 100);  // the box covers 128 of the 320 pixels
    scene.optics = Optics::average_intensity;
    const double average = worst_error(
        scene, render(scene), [](const Chord& c) { return normalised(ramp(0.5 * (c.entry + c.exit))); }, compared);
    EXPECT_LE(average, half_entry() + 1e-4);
    scene.optics = Optics::additive;
    scene.transfer_function = grey_ramp(0.01);
    const double additive = worst_error(
        scene, render(scene),
        [](const Chord& c) { return 0.01 * normalised(ramp(0.5 * (c.entry + c.exit))) * (c.t_exit - c.t_entry); },
        compared);
    EXPECT_LE(additive, 0.01 * half_entry() * 35.0 + 1e-4);
    // Two isosurfaces, red at 30 over green at 70: the CPU's composite.
    expect_two_isosurfaces(scene, render, 1e-5);
    std::printf("glray: minimum %.3g, average %.3g, additive %.3g (bounds %.3g, %.3g, %.3g)\n", minimum, average,
                additive, half_entry() + 1e-4, half_entry() + 1e-4, 0.01 * half_entry() * 35.0 + 1e-4);
#else
    GTEST_SKIP() << "built without GL (VOLREN_WITH_GL off)";
#endif
}

// glray passes over the same cells (its macrocell pass classifies them by the values, macrocell_classify.comp.glsl):
// the image the same bit for bit with skipping on and off, fewer samples with it.
TEST(BlendModes, GlrayIsosurfaceSkippingChangesNothing) {
#if VOLREN_WITH_GL
    static std::string reason;
    static const std::unique_ptr<GlContext> context = test::context_or_skip(std::nullopt, reason);
    if (!context) GTEST_SKIP() << "no OpenGL 4.5 context: " << reason;
    Scene scene = iso_shell_scene();
    scene.renderer = RendererKind::glray;
    scene.isosurfaces.values = {14.0, 8.0, 500.0};
    RenderStats skipped_stats, marched_stats;
    scene.sampling.empty_space_skipping = true;
    const Image skipped = GlRenderer(scene, *context).render(resolve_camera(scene), scene.image, {}, &skipped_stats);
    scene.sampling.empty_space_skipping = false;
    const Image marched = GlRenderer(scene, *context).render(resolve_camera(scene), scene.image, {}, &marched_stats);
    EXPECT_EQ(skipped.pixels(), marched.pixels());
    EXPECT_GT(skipped_stats.samples_skipped, 0u);
    EXPECT_LT(skipped_stats.samples, marched_stats.samples);
    // And the CPU's image, to float rounding of the lattice (glray bisects 24 times, the CPU 40).
    scene.renderer = RendererKind::cpu;
    const Image cpu = render_cpu(scene);
    double worst = 0.0;
    for (std::size_t n = 0; n < cpu.pixels().size(); ++n)
        worst = std::max(worst, double(glm::length(cpu.pixels()[n] - skipped.pixels()[n])));
    EXPECT_LE(worst, 1e-3);  // measured 2e-6; a missed or extra shell would differ by 0.1 or more
    std::printf("glray isosurface skipping: %llu of %llu samples passed over; cpu difference %.3g\n",
                static_cast<unsigned long long>(skipped_stats.samples_skipped),
                static_cast<unsigned long long>(marched_stats.samples), worst);
#else
    GTEST_SKIP() << "built without GL (VOLREN_WITH_GL off)";
#endif
}

// The slicers (gl2d, gl3d) on the same ramp: minimum, average and additive, each held to one slice of the ramp's
// change (their slices need not start at a face or end at one: a slab stands for its sample's value), gl3d's slices
// a step apart along the view and gl2d's voxel planes up to sqrt(3) voxels apart along an oblique ray.
TEST(BlendModes, TheSlicersMeetTheClosedFormsWithinOneSlice) {
#if VOLREN_WITH_GL
    static std::string reason;
    static const std::unique_ptr<GlContext> context = test::context_or_skip(std::nullopt, reason);
    if (!context) GTEST_SKIP() << "no OpenGL 4.5 context: " << reason;
    for (const RendererKind kind : {RendererKind::gl2d, RendererKind::gl3d}) {
        const double slice = kind == RendererKind::gl3d ? 0.5 : std::sqrt(3.0);
        const double one_slice = glm::length(gradient_per_voxel) * slice / (value_max - value_min);
        for (const Optics optics : {Optics::minimum_intensity, Optics::average_intensity, Optics::additive}) {
            Scene scene = ramp_scene(optics);
            scene.renderer = kind;
            if (optics == Optics::additive) scene.transfer_function = grey_ramp(0.01);
            GlRenderer renderer(scene, *context);
            const Image image = renderer.render(resolve_camera(scene), scene.image, {});
            int compared = 0;
            double error = 0.0, bound = 0.0;
            if (optics == Optics::minimum_intensity) {
                error = worst_error(
                    scene, image, [](const Chord& c) { return normalised(ramp(c.entry)); }, compared, 3.0 * slice);
                bound = one_slice + half_entry();
            } else if (optics == Optics::average_intensity) {
                error = worst_error(
                    scene, image, [](const Chord& c) { return normalised(ramp(0.5 * (c.entry + c.exit))); }, compared,
                    3.0 * slice);
                bound = one_slice + half_entry();
            } else {
                error = worst_error(
                    scene, image,
                    [](const Chord& c) {
                        return 0.01 * normalised(ramp(0.5 * (c.entry + c.exit))) * (c.t_exit - c.t_entry);
                    },
                    compared, 3.0 * slice);
                bound = 0.01 * (one_slice + half_entry()) * 35.0;  // a slice's change over at most 35 voxels of path
            }
            EXPECT_GT(compared, 80);  // of the 128 rays that hit the box, those crossing three slices (94 on gl2d)
            EXPECT_LE(error, bound) << to_string(kind) << " " << to_string(optics);
            std::printf("%s %s: error %.3g (bound %.3g)\n", std::string(to_string(kind)).c_str(),
                        std::string(to_string(optics)).c_str(), error, bound);
        }
    }
#else
    GTEST_SKIP() << "built without GL (VOLREN_WITH_GL off)";
#endif
}

}  // namespace
}  // namespace volren
