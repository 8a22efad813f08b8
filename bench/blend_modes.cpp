// What the blend modes of issue 18 cost and how exactly the isosurface blend places a surface (./run bench
// blend_modes; docs/effects.md section 6).
//
// 1. Surface position, on a distance field: a float volume holding 100 minus each voxel's distance from the centre
//    (so the isosurface of value 100 - R is the sphere of radius R, the values rise inwards, and the value past the
//    surface is the distance from it, along its normal). At several steps:
//    - optics isosurface: the depth of each ray's first crossing (RenderOptions::depth) against the ray-sphere
//      intersection, as the distance of the found point from the sphere, |(|o + t d - c|) - R|;
//    - post-classification with a sharp transfer function (opacity 0 below 100 - R, 1 from there on, so the first
//      sample at or past the surface is opaque): the surface it draws is that sample, and its colour, a ramp of the
//      value past the surface (r = (v - (100 - R)) / 4 voxels), gives the sample's distance from the sphere.
//      Unshaded, so the pixel is that colour.
//    Printed: the largest and mean distance over the rays that hit the sphere, and the frame time.
// 2. Frame time on the MNI head (512x512, 2 threads, post, step 0.5 unless given): the blend modes against
//    emission-absorption, and the isosurface blend against the post-classified sharp transfer function at each
//    step, shaded, rounds alternating; the median of the rounds.
//
// Usage: volren_blend_modes HEAD.nii.gz [--rounds N]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/geometric.hpp>

#include <volren/core/camera.h>
#include <volren/core/error.h>
#include <volren/core/scene.h>
#include <volren/cpu/raycaster.h>

namespace {

using namespace volren;

constexpr int field_size = 64;
constexpr double radius = 20.0;
constexpr double peak = 100.0;                // the field's value at the centre
constexpr double iso = peak - radius;         // the sphere's value
const glm::dvec3 centre(31.5, 30.25, 32.75);  // off the lattice's symmetry

std::shared_ptr<const Volume> distance_field() {
    auto volume = std::make_shared<Volume>(glm::ivec3(field_size), ScalarType::float32);
    for (int k = 0; k < field_size; ++k)
        for (int j = 0; j < field_size; ++j)
            for (int i = 0; i < field_size; ++i)
                volume->set_value(i, j, k, peak - glm::length(glm::dvec3(i, j, k) - centre));
    return volume;
}

struct PositionError {
    double largest = 0.0, mean = 0.0, seconds = 0.0;
    int rays = 0;
};

double seconds_of(const Scene& scene) {
    RenderOptions options;
    options.threads = 2;
    RenderStats stats;
    render_cpu(scene, options, &stats);
    return stats.seconds;
}

PositionError surface_position(double step, bool isosurface) {
    Scene scene;
    scene.volume = distance_field();
    scene.sampling.step = step;
    scene.image = {256, 256, {0.0, 0.0, 0.0}};
    Camera camera;
    camera.position = centre + glm::dvec3(-80.0, -60.0, 45.0);
    camera.look_at = centre;
    camera.up = {0.0, 0.0, 1.0};
    camera.height = 2.4 * radius;
    scene.camera = camera;
    constexpr double colour_span = 4.0;  // voxels past the surface that the colour ramp spans
    if (isosurface) {
        scene.optics = Optics::isosurface;
        scene.isosurfaces.values = {iso};
        scene.transfer_function.points = {{0.0, {1, 1, 1}, 1.0}, {100.0, {1, 1, 1}, 1.0}};
    } else {
        scene.transfer_function.points = {
            {0.0, {0, 0, 0}, 0.0}, {iso, {0, 0, 0}, 0.0}, {iso, {0, 0, 0}, 1.0}, {iso + colour_span, {1, 1, 1}, 1.0}};
    }
    std::vector<float> depth;
    RenderOptions options;
    options.depth = &depth;
    options.threads = 2;
    RenderStats stats;
    const Image image = render_cpu(scene, options, &stats);
    const CameraRays rays(camera, scene.image.width, scene.image.height);
    PositionError error;
    error.seconds = stats.seconds;
    double sum = 0.0;
    for (int y = 0; y < scene.image.height; ++y)
        for (int x = 0; x < scene.image.width; ++x) {
            const Ray ray = rays.pixel_ray(x, y);
            // The ray meets the sphere when its closest approach to the centre is within the radius, by a margin
            // of a voxel so that grazing rays (whose first sample past the surface may lie beyond the volume's
            // lattice end) are left out alike for both.
            const glm::dvec3 to_centre = centre - ray.origin;
            const double along = glm::dot(to_centre, ray.direction);
            const double miss = glm::length(to_centre - along * ray.direction);
            if (miss > radius - 1.0) continue;
            double distance = 0.0;
            if (isosurface) {
                const float t = depth[static_cast<std::size_t>(y) * scene.image.width + x];
                if (!std::isfinite(t)) {
                    distance = std::numeric_limits<double>::infinity();  // a missed hit counts as unbounded
                } else {
                    distance = std::abs(glm::length(ray.origin + double(t) * ray.direction - centre) - radius);
                }
            } else {
                distance = double(image.at(x, y).r) * colour_span;
            }
            error.largest = std::max(error.largest, distance);
            sum += distance;
            ++error.rays;
        }
    error.mean = error.rays ? sum / error.rays : 0.0;
    return error;
}

double median(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    return values[values.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "Blend modes: isosurface position error against a sharp post-classified transfer function, and "
        "frame times on the MNI head"};
    std::string head;
    int rounds = 3;
    app.add_option("head", head, "the MNI head volume (datasets/mni152_t1_1mm.nii.gz)")->required();
    app.add_option("--rounds", rounds, "alternating rounds for the frame times")->check(CLI::PositiveNumber);
    CLI11_PARSE(app, argc, argv);
    try {
        std::printf("## Surface position on a distance field (64^3, sphere of radius 20 voxels, 256x256)\n\n");
        std::printf(
            "| step (voxels) | isosurface: largest / mean distance (voxels) | frame (s) | post, sharp: largest "
            "/ mean distance (voxels) | frame (s) |\n| --- | --- | --- | --- | --- |\n");
        for (const double step : {2.0, 1.0, 0.5, 0.25, 0.125}) {
            const PositionError iso = surface_position(step, true), post = surface_position(step, false);
            std::printf("| %g | %.2g / %.2g (%d rays) | %.4f | %.3g / %.3g | %.4f |\n", step, iso.largest, iso.mean,
                        iso.rays, iso.seconds, post.largest, post.mean, post.seconds);
        }

        Scene base;
        base.volume_source = VolumeFromFile{head, -1, ""};
        base.volume = std::make_shared<const Volume>(load_scene_volume(base.volume_source));
        base.transfer_function.points = {
            {0, {0, 0, 0}, 0.0}, {90, {0.9, 0.6, 0.5}, 0.0}, {160, {1.0, 0.85, 0.75}, 0.9}, {255, {1, 1, 1}, 1.0}};
        base.shading = PhongShading{};
        base.sampling.step = 0.5;
        base.camera = OrbitView{30.0, 20.0, 1.3};
        base.image = {512, 512, {0.0, 0.0, 0.0}};
        struct Case {
            std::string name;
            Scene scene;
        };
        std::vector<Case> cases;
        cases.push_back({"emission_absorption, shaded", base});
        Scene grey = base;
        grey.shading.reset();
        grey.transfer_function.points = {{0, {0, 0, 0}, 0.0}, {30, {0.2, 0.2, 0.2}, 1.0}, {255, {1, 1, 1}, 1.0}};
        for (const Optics optics :
             {Optics::maximum_intensity, Optics::minimum_intensity, Optics::average_intensity, Optics::additive}) {
            Scene scene = grey;
            scene.optics = optics;
            if (optics == Optics::average_intensity) scene.average_range = AverageIntensityRange{30.0, 255.0};
            cases.push_back({std::string(to_string(optics)), scene});
        }
        for (const double step : {2.0, 1.0, 0.5, 0.25}) {
            Scene iso = base;
            iso.optics = Optics::isosurface;
            iso.isosurfaces.values = {120.0};
            iso.sampling.step = step;
            char name[64];
            std::snprintf(name, sizeof name, "isosurface 120, step %g", step);
            cases.push_back({name, iso});
            Scene sharp = base;
            sharp.transfer_function.points = {{0, {1, 0.95, 0.9}, 0.0},
                                              {120, {1, 0.95, 0.9}, 0.0},
                                              {120, {1, 0.95, 0.9}, 1.0},
                                              {255, {1, 0.95, 0.9}, 1.0}};
            sharp.sampling.step = step;
            std::snprintf(name, sizeof name, "post, sharp at 120, step %g", step);
            cases.push_back({name, sharp});
        }
        std::vector<std::vector<double>> seconds(cases.size());
        for (int round = 0; round < rounds; ++round)
            for (std::size_t n = 0; n < cases.size(); ++n)
                seconds[n].push_back(seconds_of(cases[n].scene));
        std::printf("\n## Frame time on the MNI head (512x512, 2 threads; median of %d alternating rounds)\n\n",
                    rounds);
        std::printf("| scene | frame (s) | relative to emission_absorption |\n| --- | --- | --- |\n");
        const double reference = median(seconds[0]);
        for (std::size_t n = 0; n < cases.size(); ++n)
            std::printf("| %s | %.4f | %.2f |\n", cases[n].name.c_str(), median(seconds[n]),
                        median(seconds[n]) / reference);
    } catch (const Error& e) {
        std::fprintf(stderr, "volren_blend_modes: %s\n", e.what());
        return 1;
    }
    return 0;
}
