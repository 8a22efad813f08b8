// Cropping and clipping on the CPU renderer (issue 18, include/volren/core/cut_region.h), the properties beyond the
// closed forms of stability_test's CroppedAndCutByObliquePlanes:
//  - the lattice is the uncut one: a pixel whose ray the cut does not shorten is bit-identical to the uncut render,
//    and one whose chord lies wholly outside is the background; only the rays the cut crosses change;
//  - empty-space skipping on and off, any thread count, and the volume read in place give the same image with a cut;
//  - cut-away voxels cast no shadow: a cut scene is bit-identical to the same scene whose cut-away voxels are
//    transparent.
// Whether a ray is cut is decided here in world space from the test's own pixel rays (support/pixel_ray.h) and
// chords (support/chord_length.h), with a margin of 1e-6 so that rounding at a plane grazing a chord's end cannot
// decide it.

#include <volren/cpu/raycaster.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <gtest/gtest.h>

#include "support/chord_length.h"
#include "support/engine_scene.h"
#include "support/pixel_ray.h"

#include <volren/core/generators.h>

namespace volren {
namespace {

bool same_pixel(const glm::vec4& a, const glm::vec4& b) {
    return std::memcmp(&a, &b, sizeof(glm::vec4)) == 0;
}

/// The chord's ends [t0, t1] through the volume's box along a pixel ray (t1 < t0: a miss).
struct Chord {
    glm::dvec3 origin, direction;
    double t0, t1;
};
Chord chord_of(const Scene& scene, int x, int y) {
    const Camera camera = resolve_camera(scene);
    const test::PixelRay ray = test::pixel_ray(camera, scene.image.width, scene.image.height, x, y);
    const glm::dvec3 lo = scene.volume->bounds_min(), hi = scene.volume->bounds_max();
    double t0 = 0.0, t1 = 1e300;
    for (int axis = 0; axis < 3; ++axis) {
        if (ray.direction[axis] == 0.0) {
            if (ray.origin[axis] < lo[axis] || ray.origin[axis] > hi[axis]) return {ray.origin, ray.direction, 1, 0};
            continue;
        }
        const double a = (lo[axis] - ray.origin[axis]) / ray.direction[axis];
        const double b = (hi[axis] - ray.origin[axis]) / ray.direction[axis];
        t0 = std::max(t0, std::min(a, b));
        t1 = std::min(t1, std::max(a, b));
    }
    return {ray.origin, ray.direction, t0, t1};
}

double side(const ClipPlane& plane, const glm::dvec3& p) {
    return glm::dot(plane.normal, p - plane.point);
}

Scene cut_engine(Classification classification, Optics optics) {
    Scene scene = test::engine_scene(optics == Optics::emission_absorption, 61, 47);
    scene.classification = classification;
    scene.optics = optics;
    scene.sampling.jitter = true;
    return scene;
}

struct Pipeline {
    std::string name;
    Classification classification;
    Optics optics;
};
const std::vector<Pipeline> pipelines = {
    {"post", Classification::post, Optics::emission_absorption},
    {"pre", Classification::pre, Optics::emission_absorption},
    {"pre_grey", Classification::pre_grey, Optics::emission_absorption},
    {"preintegrated", Classification::preintegrated, Optics::emission_absorption},
    {"emission", Classification::post, Optics::emission},
    {"absorption", Classification::post, Optics::absorption},
    {"maximum_intensity", Classification::post, Optics::maximum_intensity},
};

TEST(Cut, RaysTheCutDoesNotShortenAreBitIdenticalAndTheRestChange) {
    for (const Pipeline& pipeline : pipelines) {
        SCOPED_TRACE(pipeline.name);
        Scene uncut = cut_engine(pipeline.classification, pipeline.optics);
        const Image reference = render_cpu(uncut);
        Scene scene = uncut;
        // Oblique to the view (60 degrees from it), through the centre: a band of rays crosses the plane, those
        // on either side of the band lie wholly in or out.
        const Camera camera = resolve_camera(scene);
        const glm::dvec3 forward = glm::normalize(camera.look_at - camera.position);
        const glm::dvec3 right = glm::normalize(glm::cross(forward, camera.up));
        const ClipPlane plane{scene.volume->world_centre() + glm::dvec3(2.0, -1.0, 0.5),
                              glm::normalize(forward + 1.7 * right)};
        scene.cut.clip_planes = {plane};
        const Image image = render_cpu(scene);
        int untouched = 0, cut_away = 0, crossed = 0, crossed_changed = 0;
        for (int y = 0; y < scene.image.height; ++y)
            for (int x = 0; x < scene.image.width; ++x) {
                const Chord chord = chord_of(scene, x, y);
                if (!(chord.t1 - chord.t0 > 1e-6)) continue;  // misses or grazes the box: not classified here
                const double s0 = side(plane, chord.origin + chord.direction * chord.t0);
                const double s1 = side(plane, chord.origin + chord.direction * chord.t1);
                if (s0 > 1e-6 && s1 > 1e-6) {
                    ++untouched;
                    EXPECT_TRUE(same_pixel(image.at(x, y), reference.at(x, y))) << "untouched pixel " << x << "," << y;
                } else if (s0 < -1e-6 && s1 < -1e-6) {
                    ++cut_away;
                    EXPECT_TRUE(same_pixel(image.at(x, y), glm::vec4(glm::vec3(scene.image.background), 0.0f)))
                        << "cut-away pixel " << x << "," << y << " is the background";
                } else if ((s0 > 1e-6) != (s1 > 1e-6)) {
                    ++crossed;
                    crossed_changed += !same_pixel(image.at(x, y), reference.at(x, y));
                }
            }
        // The plane leaves each kind on hundreds of pixels of the 61 x 47 image; a cut that changed nothing (or
        // everything) fails one of these.
        EXPECT_GT(untouched, 200);
        EXPECT_GT(cut_away, 200);
        EXPECT_GT(crossed, 200);
        // Most rays the plane crosses change; under maximum_intensity only those whose maximum was cut away (a
        // third of them here).
        EXPECT_GT(crossed_changed, pipeline.optics == Optics::maximum_intensity ? crossed / 5 : crossed / 2)
            << "the rays the plane crosses change";
    }
}

TEST(Cut, TheImageIsTheSameWithOrWithoutSkippingAndForAnyThreadCount) {
    Scene scene = cut_engine(Classification::post, Optics::emission_absorption);
    scene.cut.crop = CropBox{scene.volume->bounds_min() + glm::dvec3(2.3, 1.1, 1.2),
                             scene.volume->bounds_max() - glm::dvec3(1.4, 3.7, 0.3)};
    scene.cut.clip_planes = {{scene.volume->world_centre(), glm::normalize(glm::dvec3(-0.3, 0.8, 0.5))}};
    for (const Classification classification : {Classification::post, Classification::preintegrated}) {
        scene.classification = classification;
        SCOPED_TRACE(std::string(to_string(classification)));
        RenderStats stats;
        const Image one = render_cpu(scene, {.threads = 1}, &stats);
        EXPECT_GT(stats.samples_skipped, 0u) << "skipping ran";
        const Image two = render_cpu(scene, {.threads = 3});
        Scene no_skipping = scene;
        no_skipping.sampling.empty_space_skipping = false;
        const Image unskipped = render_cpu(no_skipping, {.threads = 2});
        ASSERT_EQ(one.pixels().size(), two.pixels().size());
        ASSERT_EQ(one.pixels().size(), unskipped.pixels().size());
        EXPECT_EQ(std::memcmp(one.pixels().data(), two.pixels().data(), one.pixels().size() * sizeof(glm::vec4)), 0);
        EXPECT_EQ(std::memcmp(one.pixels().data(), unskipped.pixels().data(), one.pixels().size() * sizeof(glm::vec4)),
                  0);
    }
}

TEST(Cut, CutAwayVoxelsCastNoShadow) {
    // A constant medium lit from +x through a plane keeping x <= 4.4 (index = world: unit spacing, origin 0). With
    // the nearest filter every kept sample reads a voxel at x <= 4, and its central-difference gradient voxels at
    // x <= 5, so zeroing the voxels at x >= 6 (transparent) changes no sample: the two images agree bit for bit
    // exactly when the cut-away voxels (x >= 5) cast no shadow in either. Voxel (0, 0, 0) is 0 in both, so that
    // both have the same value range (the tables span it).
    GeneratorOptions options;
    options.dims = {14, 12, 10};
    options.value = 200.0;
    Scene scene;
    auto medium = std::make_shared<Volume>(generate("constant", options));
    medium->set_value(0, 0, 0, 0.0);
    scene.volume = medium;
    scene.transfer_function.points = {{0, {1, 1, 1}, 0.0}, {1, {0.9, 0.7, 0.4}, 0.25}, {255, {0.9, 0.7, 0.4}, 0.25}};
    scene.filter = Filter::nearest;
    PhongShading phong;
    phong.headlight = false;
    phong.light_direction = glm::normalize(glm::dvec3(1.0, 0.3, 0.2));
    scene.shading = phong;
    scene.shadows = Shadows{};
    scene.image = {32, 28, {0, 0, 0}};
    scene.camera = OrbitView{-60.0, 20.0, 1.0};
    scene.cut.clip_planes = {{{4.4, 0.0, 0.0}, {-1.0, 0.0, 0.0}}};
    const Image cut = render_cpu(scene);

    auto zeroed = std::make_shared<Volume>(*scene.volume);
    for (int k = 0; k < options.dims.z; ++k)
        for (int j = 0; j < options.dims.y; ++j)
            for (int i = 6; i < options.dims.x; ++i)
                zeroed->set_value(i, j, k, 0.0);
    Scene transparent = scene;
    transparent.volume = zeroed;
    const Image reference = render_cpu(transparent);
    ASSERT_EQ(cut.pixels().size(), reference.pixels().size());
    EXPECT_EQ(std::memcmp(cut.pixels().data(), reference.pixels().data(), cut.pixels().size() * sizeof(glm::vec4)), 0);
    // And the shadow is there: without shadows the lit face is brighter somewhere.
    Scene unshadowed = scene;
    unshadowed.shadows.reset();
    const Image bright = render_cpu(unshadowed);
    double difference = 0.0;
    for (std::size_t n = 0; n < cut.pixels().size(); ++n)
        difference = std::max(difference, double(glm::length(bright.pixels()[n] - cut.pixels()[n])));
    EXPECT_GT(difference, 0.01);
}

TEST(Cut, ACropBoxOverlapsATurnedGridOnlyWhereItMeetsTheGridItself) {
    // A grid turned 45 degrees about z: its axis-aligned bounds have empty corners. crop_overlaps is checked
    // against an independent test, a dense lattice of points inside the turned box (any strictly inside the crop
    // box: they overlap), over crop boxes placed in the bounds' corners, across the grid and beside it.
    VolumeGrid grid(glm::ivec3(11, 11, 5), glm::dvec3(1.0, 1.0, 2.0), glm::dvec3(0.0));
    const double c = std::sqrt(0.5);
    grid.set_direction(glm::dmat3(glm::dvec3(c, c, 0.0), glm::dvec3(-c, c, 0.0), glm::dvec3(0.0, 0.0, 1.0)));
    auto inside_points = [&](const CropBox& crop) {
        for (int k = 0; k <= 40; ++k)
            for (int j = 0; j <= 100; ++j)
                for (int i = 0; i <= 100; ++i) {
                    const glm::dvec3 index(i * 0.1, j * 0.1, k * 0.1);
                    const glm::dvec3 p = grid.origin() + grid.direction() * (grid.spacing() * index);
                    if (glm::all(glm::greaterThan(p, crop.min)) && glm::all(glm::lessThan(p, crop.max))) return true;
                }
        return false;
    };
    const glm::dvec3 low = grid.world_bounds_min(), high = grid.world_bounds_max();
    int overlapping = 0, apart = 0;
    for (double x = low.x - 2.0; x < high.x + 2.0; x += 1.7)
        for (double y = low.y - 2.0; y < high.y + 2.0; y += 1.7) {
            const CropBox crop{{x, y, -1.0}, {x + 1.5, y + 1.5, 3.0}};
            const bool expected = inside_points(crop);
            EXPECT_EQ(crop_overlaps(crop, grid), expected) << "crop at " << x << ", " << y;
            (expected ? overlapping : apart) += 1;
        }
    // Both kinds occur, and some of the apart ones lie inside the axis-aligned bounds (its empty corners).
    EXPECT_GT(overlapping, 10);
    EXPECT_GT(apart, 10);
    const CropBox corner{{low.x + 0.1, low.y + 0.1, 0.0}, {low.x + 2.0, low.y + 2.0, 4.0}};
    EXPECT_FALSE(crop_overlaps(corner, grid)) << "an empty corner of the bounds";
    EXPECT_FALSE(inside_points(corner));
}

}  // namespace
}  // namespace volren
