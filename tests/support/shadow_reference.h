#pragma once
// Test support: a brute-force reference for shadows (thesis eq. 3.7) and the scenes it is compared on, shared by
// tests/cpu/shadows_reference_test.cpp and tests/gl/gl_shadows_reference_gl_test.cpp.
//
// Per pixel the primary ray is marched finely (midpoint rule, double precision) and at every sample that emits a
// second ray is marched to the directional light through the volume. Written here, independently of the
// renderers: the voxels' trilinear reconstruction, the transfer function's continuous TransferFunction1D::evaluate
// (no table), extinction -ln(1 - alpha) / opacity_unit_distance. Only the normals come from the library
// (compute_gradients, interpolated trilinearly as the renderers do), because Phong's factor is part of the scene,
// not of the shadows under test.

#include <algorithm>
#include <cmath>
#include <future>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <volren/core/camera.h>
#include <volren/core/generators.h>
#include <volren/core/gradient.h>
#include <volren/core/image.h>
#include <volren/core/scene.h>

namespace volren::test {

struct ShadowReferenceSteps {
    double view_voxels = 1.0 / 16.0;   ///< primary-ray step, in voxels (smallest spacing)
    double light_voxels = 1.0 / 16.0;  ///< light-ray step, in voxels
};

/// Eq. 3.7 by brute force: the scene's camera, orthographic or perspective; post-classification of a 1D transfer
/// function, emission-absorption, trilinear filtering, Phong (or unshaded with a headlight, as the renderers do)
/// with a fixed or head light. lit = false: the light's transmittance is taken as 1 (the same image without
/// shadows, for the renderers' floor).
class ShadowReference {
public:
    explicit ShadowReference(const Scene& scene, ShadowReferenceSteps steps = {})
        : scene_(scene), steps_(steps), volume_(*scene.volume), dims_(volume_.dims()) {
        values_.resize(static_cast<std::size_t>(dims_.x) * dims_.y * dims_.z);
        for (std::size_t n = 0; n < values_.size(); ++n)
            values_[n] = volume_.value(n);
        if (scene.shading) gradients_ = compute_gradients(volume_, scene.gradient);
        smallest_spacing_ = std::min({volume_.spacing().x, volume_.spacing().y, volume_.spacing().z});
    }

    Image render(const Camera& camera, bool lit = true) const {
        const CameraRays rays(camera, scene_.image.width, scene_.image.height);
        const glm::dvec3 to_viewer = -rays.view_direction();
        const glm::dvec3 to_light =
            scene_.shading && !scene_.shading->headlight ? glm::normalize(scene_.shading->light_direction) : to_viewer;
        Image image(scene_.image.width, scene_.image.height);
        // Rows in parallel: the reference is a few seconds of work per image.
        const int threads = std::max(1u, std::thread::hardware_concurrency());
        std::vector<std::future<void>> rows;
        for (int t = 0; t < threads; ++t)
            rows.push_back(std::async(std::launch::async, [&, t] {
                for (int y = t; y < image.height(); y += threads)
                    for (int x = 0; x < image.width(); ++x)
                        image.at(x, y) = pixel(rays.pixel_ray(x, y), to_viewer, to_light, lit);
            }));
        for (auto& row : rows)
            row.get();
        return image;
    }

private:
    /// The ray's parameter interval inside the volume's box (world), empty when t_far <= t_near.
    std::pair<double, double> clip(const glm::dvec3& origin, const glm::dvec3& direction) const {
        double t_near = 0.0, t_far = std::numeric_limits<double>::infinity();
        const glm::dvec3 low = volume_.bounds_min(), high = volume_.bounds_max();
        for (int a = 0; a < 3; ++a) {
            if (direction[a] == 0.0) {
                if (origin[a] < low[a] || origin[a] > high[a]) return {0.0, 0.0};
                continue;
            }
            double t0 = (low[a] - origin[a]) / direction[a], t1 = (high[a] - origin[a]) / direction[a];
            if (t0 > t1) std::swap(t0, t1);
            t_near = std::max(t_near, t0);
            t_far = std::min(t_far, t1);
        }
        return {t_near, t_far};
    }

    /// Trilinear weights at world position x: the voxel below and the fractions.
    void locate(const glm::dvec3& x, glm::ivec3& base, glm::dvec3& f) const {
        const glm::dvec3 p =
            glm::clamp((x - volume_.origin()) / volume_.spacing(), glm::dvec3(0.0), glm::dvec3(dims_ - 1));
        base = glm::min(glm::ivec3(p), glm::max(dims_ - 2, glm::ivec3(0)));
        f = p - glm::dvec3(base);
    }
    template <class T, class At>
    T trilinear(const glm::ivec3& base, const glm::dvec3& f, const At& at) const {
        T sum(0.0);
        for (int c = 0; c < 8; ++c) {
            const glm::ivec3 corner = glm::min(base + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1), dims_ - 1);
            const double w = ((c & 1) ? f.x : 1.0 - f.x) * ((c & 2) ? f.y : 1.0 - f.y) * ((c & 4) ? f.z : 1.0 - f.z);
            sum +=
                w * at(static_cast<std::size_t>(corner.x) +
                       static_cast<std::size_t>(dims_.x) * (corner.y + static_cast<std::size_t>(dims_.y) * corner.z));
        }
        return sum;
    }
    /// (colour, extinction per world unit) at world position x.
    glm::dvec4 classify(const glm::dvec3& x, glm::ivec3& base, glm::dvec3& f) const {
        locate(x, base, f);
        const double value = trilinear<double>(base, f, [&](std::size_t n) { return values_[n]; });
        const glm::dvec4 entry = scene_.transfer_function.evaluate(value);
        const double alpha = std::min(entry.a, 1.0 - 1e-12);
        return {glm::dvec3(entry), -std::log1p(-alpha) / scene_.transfer_function.opacity_unit_distance};
    }
    double extinction(const glm::dvec3& x) const {
        glm::ivec3 base;
        glm::dvec3 f;
        return classify(x, base, f).a;
    }

    /// exp(-integral of extinction) from x to where the ray towards the light leaves the box (midpoint rule).
    double light_transmittance(const glm::dvec3& x, const glm::dvec3& to_light) const {
        const double length = clip(x, to_light).second;
        if (!(length > 0.0)) return 1.0;
        const int count = std::max(1, static_cast<int>(std::ceil(length / (steps_.light_voxels * smallest_spacing_))));
        const double h = length / count;
        double depth = 0.0;
        for (int n = 0; n < count && depth < 40.0; ++n)
            depth += extinction(x + to_light * ((n + 0.5) * h)) * h;
        return std::exp(-depth);
    }

    /// Phong's (diffuse-and-ambient) factor in the light's shadow, as src/cpu/shading.h has it: the normal is the
    /// negated gradient turned to the viewer; a zero gradient is lit as facing the light; ambient is not shadowed.
    double lighting(const glm::ivec3& base, const glm::dvec3& f, const glm::dvec3& to_viewer,
                    const glm::dvec3& to_light, double transmittance) const {
        if (!scene_.shading) return transmittance;
        const PhongShading& phong = *scene_.shading;
        const glm::dvec3 gradient =
            trilinear<glm::dvec3>(base, f, [&](std::size_t n) { return glm::dvec3(gradients_[n]); });
        double facing = 1.0;
        if (glm::dot(gradient, gradient) > 0.0) {
            glm::dvec3 normal = -glm::normalize(gradient);
            if (glm::dot(normal, to_viewer) < 0.0) normal = -normal;
            facing = std::max(glm::dot(normal, to_light), 0.0);
        }
        return phong.ambient + transmittance * phong.diffuse * facing;
    }

    glm::vec4 pixel(const Ray& ray, const glm::dvec3& to_viewer, const glm::dvec3& to_light, bool lit) const {
        const auto [t_near, t_far] = clip(ray.origin, ray.direction);
        glm::dvec3 colour(0.0);
        double view_transmittance = 1.0;
        if (t_far > t_near) {
            const int count = static_cast<int>(std::ceil((t_far - t_near) / (steps_.view_voxels * smallest_spacing_)));
            const double h = (t_far - t_near) / count;
            for (int n = 0; n < count && view_transmittance > 1e-9; ++n) {
                const glm::dvec3 x = ray.origin + ray.direction * (t_near + (n + 0.5) * h);
                glm::ivec3 base;
                glm::dvec3 f;
                const glm::dvec4 sample = classify(x, base, f);
                if (!(sample.a > 0.0)) continue;
                const double opacity = -std::expm1(-sample.a * h);
                if (glm::dvec3(sample) != glm::dvec3(0.0)) {
                    const double transmittance = lit ? light_transmittance(x, to_light) : 1.0;
                    const glm::dvec3 shaded = glm::min(
                        glm::dvec3(sample) * lighting(base, f, to_viewer, to_light, transmittance), glm::dvec3(1.0));
                    colour += view_transmittance * opacity * shaded;
                }
                view_transmittance *= 1.0 - opacity;
            }
        }
        const glm::dvec3 background = scene_.image.background * view_transmittance;
        return {glm::vec3(colour + background), static_cast<float>(1.0 - view_transmittance)};
    }

    const Scene& scene_;
    ShadowReferenceSteps steps_;
    const Volume& volume_;
    glm::ivec3 dims_;
    std::vector<double> values_;
    std::vector<glm::vec3> gradients_;
    double smallest_spacing_ = 1.0;
};

/// The reference for the scene's own camera (a Camera), without the light's transmittance and with it.
struct ReferenceImages {
    Image unlit, lit;
};
inline ReferenceImages reference_images(const Scene& scene) {
    const Camera& camera = std::get<Camera>(scene.camera);
    const ShadowReference reference(scene);
    return {reference.render(camera, false), reference.render(camera)};
}

/// The two branches of half-angle slicing (gl3d composites differently in each): the light on the viewer's side
/// (eye front to back) and from behind the volume (eye back to front).
enum class LightSide { viewer, behind };
inline const char* name(LightSide side) {
    return side == LightSide::viewer ? "viewer_side" : "from_behind";
}

enum class ShadowScene { occluder, blob };
inline const char* name(ShadowScene scene) {
    return scene == ShadowScene::occluder ? "occluder" : "blob";
}

/// The cases both halves measure, every scene with the light on each side; named "SCENE_SIDE" by shadow_case_name.
struct ShadowCase {
    ShadowScene scene;
    LightSide side;
};
inline constexpr ShadowCase shadow_cases[] = {{ShadowScene::occluder, LightSide::viewer},
                                              {ShadowScene::occluder, LightSide::behind},
                                              {ShadowScene::blob, LightSide::viewer},
                                              {ShadowScene::blob, LightSide::behind}};
inline std::string shadow_case_name(const ::testing::TestParamInfo<ShadowCase>& info) {
    return std::string(name(info.param.scene)) + "_" + name(info.param.side);
}

/// 48 x 48 images of 32^3 float volumes, trilinear, Phong (ambient 0.2, diffuse 0.8, no highlight) from a fixed
/// oblique light, black background, sampling step 1/4 voxel, no early termination:
/// - occluder: a lit layer (value 100, voxels z 3..8, alpha 0.1 per unit) under an occluding slab that emits
///   nothing (value 200, z 19..23, x 0..14, alpha 0.3 per unit), light from above at 37 degrees (0.6, 0, 0.8): the
///   slab's shadow (transmittance about 0.1) falls on half of the layer; seen from above (light on the viewer's side)
///   or from below (from behind);
/// - blob: the `sphere` generator (a ball of radius 0.8 with a smooth edge) with opacity rising with the value to
///   0.08 per unit: a soft ball shadowing itself (about 2 optical depths across), light (1, 0.5, 0.8).
/// The camera looks at the centre from an oblique direction, on the light's side or opposite.
inline Scene shadow_scene(ShadowScene which, LightSide side) {
    Scene scene;
    constexpr int size = 32;
    GeneratorOptions options;
    options.dims = glm::ivec3(size);
    options.type = ScalarType::float32;
    glm::dvec3 to_light;
    if (which == ShadowScene::occluder) {
        auto volume = std::make_shared<Volume>(glm::ivec3(size), ScalarType::float32);
        for (int k = 0; k < size; ++k)
            for (int j = 0; j < size; ++j)
                for (int i = 0; i < size; ++i) {
                    const bool layer = k >= 3 && k <= 8, occluder = k >= 19 && k <= 23 && i <= 14;
                    volume->set_value(i, j, k, layer ? 100.0 : occluder ? 200.0 : 0.0);
                }
        scene.volume = volume;
        scene.transfer_function.points = {{0.0, {0, 0, 0}, 0.0},        {60.0, {0, 0, 0}, 0.0},
                                          {90.0, {1.0, 0.8, 0.6}, 0.1}, {120.0, {1.0, 0.8, 0.6}, 0.1},
                                          {150.0, {0, 0, 0}, 0.3},      {255.0, {0, 0, 0}, 0.3}};
        to_light = glm::normalize(glm::dvec3(0.6, 0.0, 0.8));
    } else {
        scene.volume = std::make_shared<const Volume>(generate("sphere", options));
        scene.transfer_function.points = {{0.0, {0.9, 0.7, 0.5}, 0.0}, {255.0, {0.9, 0.7, 0.5}, 0.08}};
        to_light = glm::normalize(glm::dvec3(1.0, 0.5, 0.8));
    }
    scene.shading = PhongShading{0.2, 0.8, 0.0, 1.0, false, to_light};
    scene.shadows = Shadows{};
    scene.sampling.step = 0.25;
    scene.sampling.early_termination = 1.0;
    scene.image = {48, 48, {0.0, 0.0, 0.0}};
    Camera camera;
    camera.projection = Projection::orthographic;
    const glm::dvec3 centre(0.5 * (size - 1));
    // Viewer's side: the camera half-way between the light and the z axis, turned a little; behind: opposite.
    const glm::dvec3 towards_camera = glm::normalize(glm::dvec3(-0.3, -0.2, 1.0) + 0.3 * to_light);
    camera.position = centre + 100.0 * (side == LightSide::viewer ? towards_camera : -towards_camera);
    camera.look_at = centre;
    camera.up = {0.0, 1.0, 0.0};
    camera.height = 1.25 * size;
    scene.camera = camera;
    return scene;
}

/// RMSE limits against the reference for the light volume (the CPU's, which glray sweeps the same way up to float
/// rounding), per scene and quality: about 1.3 times the worse light side measured after the cells' extinction was
/// tent-filtered along the sweep (docs/effects.md, section 2, "Which is closer to eq. 3.7"). What they allow:
/// - the floor without shadows (primary rays at 1/4 voxel, the 1D table's nearest entry: 0.0025 / 0.0040 on the
///   occluder, 0.0010 / 0.0013 on the blob), which shadows mostly darken;
/// - at high, the light volume's classification at the voxels: it interpolates the voxels' extinction along the
///   light where eq. 3.7 classifies the interpolated value, which at the slab's two one-voxel edges adds about 0.03
///   optical depth each (the trapezoid's sigma_200 / 2 against the integral of sigma(200 f) over f); the shadowed
///   layer is about 6% too dark: occluder 0.0048 / 0.0058;
/// - at medium and low, cells 31/16 and 31/8 voxels apart: the trilinear look-up rounds the shadow's edge over a
///   cell and the sweep's bilinear steps blur it, occluder 0.0065 / 0.0076 and 0.0100 / 0.0098 (before the tent
///   filter, the nearest voxel per cell counted the 5-voxel slab as 7.75 voxels at low: 0.0168 / 0.0157, which the
///   low limit rejects); blob 0.0020 / 0.0011 and 0.0036 / 0.0037.
inline double light_volume_rmse_limit(ShadowScene scene, Shadows::Quality quality) {
    const int q = static_cast<int>(quality);  // high, medium, low
    constexpr double occluder[3] = {0.0075, 0.010, 0.013}, blob[3] = {0.0010, 0.0027, 0.0050};
    return scene == ShadowScene::occluder ? occluder[q] : blob[q];
}

/// The largest absolute difference of any colour channel (RGB: the reference's alpha is not compared).
inline double max_rgb_difference(const Image& a, const Image& b) {
    double worst = 0.0;
    for (std::size_t n = 0; n < a.pixels().size(); ++n)
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, double(std::abs(a.pixels()[n][c] - b.pixels()[n][c])));
    return worst;
}

}  // namespace volren::test
