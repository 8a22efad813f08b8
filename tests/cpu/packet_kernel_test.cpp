// The SIMD packet kernel (src/cpu/packet_march.cpp) against the scalar kernel it replaces: every pixel bit-identical
// and every counter (rays, samples, skipped samples, early terminations) equal, on each SIMD width this machine
// can run (SSE4: 4 lanes, AVX2: 8, AVX-512: 16), for the cases that exercise the packet kernel's own code: colour
// and grey transfer functions, shading, 8-bit and float voxels (16-bit data is read as its float copy), jitter,
// empty-space skipping, early termination on and off, a crop box and a clip plane, a perspective camera inside
// the volume, NaN voxels, a
// 1-voxel-wide axis (no +x neighbour) and a volume of 4 voxels (the 32-bit read at the buffer's end).
// The scalar kernel is the reference: its images are checked against closed forms elsewhere (raycaster_test,
// stability_test); here the claim is only "the same image", so the threshold is 0.

#include <volren/cpu/raycaster.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "support/engine_scene.h"

#include <volren/core/generators.h>

namespace volren {
namespace {

struct Frame {
    Image image;
    RenderStats stats;
};

Frame render(const Scene& scene, bool scalar, int threads = 2) {
    StageForcing forcing;
    forcing.scalar_kernel = scalar;
    const CpuRaycaster raycaster(scene, forcing);
    Frame frame;
    frame.image = raycaster.render(resolve_camera(scene), scene.image, {.threads = threads}, &frame.stats);
    return frame;
}

/// Pixels compared as bytes: NaN == NaN and -0 != +0 would both hide in a float comparison.
void expect_same_frame(const Frame& packets, const Frame& scalar) {
    ASSERT_EQ(packets.image.pixels().size(), scalar.image.pixels().size());
    std::size_t different = 0;
    for (std::size_t n = 0; n < scalar.image.pixels().size(); ++n)
        different += std::memcmp(&packets.image.pixels()[n], &scalar.image.pixels()[n], sizeof(glm::vec4)) != 0;
    EXPECT_EQ(different, 0u) << "pixels that differ from the scalar kernel's";
    EXPECT_EQ(packets.stats.rays, scalar.stats.rays);
    EXPECT_EQ(packets.stats.samples, scalar.stats.samples);
    EXPECT_EQ(packets.stats.samples_skipped, scalar.stats.samples_skipped);
    EXPECT_EQ(packets.stats.rays_terminated_early, scalar.stats.rays_terminated_early);
}

/// Something is drawn: a comparison of two background images would prove nothing.
std::size_t covered_pixels(const Image& image) {
    std::size_t covered = 0;
    for (const glm::vec4& pixel : image.pixels())
        covered += pixel.a > 0.0f;
    return covered;
}

struct Case {
    std::string name;
    Scene scene;
};

Scene engine(bool shaded, ScalarType type = ScalarType::uint8) {
    Scene scene = test::engine_scene(shaded, 61, 47);  // not a multiple of the tile or of any lane count
    if (type != ScalarType::uint8) {
        GeneratorOptions options;
        options.dims = scene.volume->dims();
        options.type = type;
        scene.volume = std::make_shared<const Volume>(generate("engine_like", options));
    }
    return scene;
}

std::vector<Case> cases() {
    std::vector<Case> all;
    all.push_back({"unshaded", engine(false)});
    all.push_back({"shaded", engine(true)});
    {
        Scene grey = engine(true);
        for (auto& point : grey.transfer_function.points)
            point.rgb = glm::dvec3(point.rgb.x);
        all.push_back({"shaded_grey", grey});
        grey.shading.reset();
        all.push_back({"unshaded_grey", grey});
    }
    all.push_back({"float_voxels_shaded", engine(true, ScalarType::float32)});
    all.push_back({"uint16_voxels", engine(false, ScalarType::uint16)});
    {
        Scene jittered = engine(true);
        jittered.sampling.jitter = true;
        all.push_back({"jittered", jittered});
    }
    {
        Scene no_termination = engine(true);
        no_termination.sampling.early_termination = 1.0;
        all.push_back({"termination_off", no_termination});
        Scene early = engine(false);
        early.sampling.early_termination = 0.3;
        all.push_back({"termination_0.3", early});
    }
    {
        // Opaque from the lowest value: no macrocell is empty, the walk still runs.
        Scene dense = engine(true);
        dense.transfer_function.points = {{0, {0.2, 0.6, 0.9}, 0.02}, {255, {1, 0.9, 0.8}, 0.6}};
        all.push_back({"nothing_skipped", dense});
    }
    {
        // Cropped and clipped (issue 18): rays start at lattice point `first`, after a leading segment from the cut.
        Scene cut = engine(true);
        cut.sampling.jitter = true;
        cut.cut.crop = CropBox{cut.volume->bounds_min() + glm::dvec3(3.3, 1.7, 0.6),
                               cut.volume->bounds_max() - glm::dvec3(2.1, 4.9, 1.4)};
        cut.cut.clip_planes = {{cut.volume->world_centre(), glm::normalize(glm::dvec3(0.5, -0.7, 0.4))}};
        all.push_back({"cropped_and_clipped", cut});
    }
    {
        Scene inside = engine(true);
        Camera camera;
        camera.projection = Projection::perspective;
        camera.position = inside.volume->world_centre() + glm::dvec3(3.0, -2.0, 1.5);
        camera.look_at = inside.volume->world_centre() + glm::dvec3(-20.0, 8.0, -3.0);
        camera.up = {0.0, 0.0, 1.0};
        camera.fov_y = 70.0;
        inside.camera = camera;
        all.push_back({"perspective_inside", inside});
    }
    {
        GeneratorOptions options;
        options.dims = {20, 18, 16};
        options.type = ScalarType::float32;
        Volume volume = generate("sphere", options);
        const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
        auto voxels = volume.data<float>();
        for (std::size_t n = 0; n < voxels.size(); n += 37)
            voxels[n] = n % 2 ? nan : inf;
        Scene scene;
        scene.volume = std::make_shared<const Volume>(std::move(volume));
        scene.transfer_function.points = {{0, {1, 0.3, 0.1}, 0.0}, {60, {1, 0.3, 0.1}, 0.4}, {255, {1, 1, 1}, 0.9}};
        scene.shading = PhongShading{};
        scene.image = {33, 29, {0.1, 0.1, 0.2}};
        scene.camera = OrbitView{20.0, 30.0, 1.3};
        all.push_back({"nan_and_inf_voxels", scene});
    }
    {
        // Two voxels along x, and a volume of 2 x 2 x 2: the last voxel pairs sit at the buffer's end, where the
        // 32-bit read is moved back (a box of 1 voxel along an axis has no interior and draws nothing).
        Scene thin;
        GeneratorOptions options;
        options.dims = {2, 24, 20};
        thin.volume = std::make_shared<const Volume>(generate("ramp", options));
        thin.transfer_function.points = {{0, {0.9, 0.4, 0.2}, 0.1}, {255, {0.2, 0.5, 1.0}, 0.8}};
        thin.image = {31, 27, {0, 0, 0}};
        thin.camera = OrbitView{60.0, 10.0, 1.1};
        all.push_back({"two_voxels_along_x", thin});
        Scene eight = thin;
        GeneratorOptions tiny;
        tiny.dims = {2, 2, 2};
        eight.volume = std::make_shared<const Volume>(generate("ramp", tiny));
        eight.camera = OrbitView{30.0, 40.0, 1.1};
        all.push_back({"eight_voxels", eight});
    }
    return all;
}

/// The SIMD targets of the packet kernel that this CPU runs.
std::vector<std::int64_t> runnable_targets() {
    std::vector<std::int64_t> targets;
    for (const std::int64_t target : {HWY_AVX3, HWY_AVX2, HWY_SSE4})
        if (hwy::SupportedTargets() & target) targets.push_back(target);
    return targets;
}

TEST(PacketKernel, MatchesTheScalarKernelOnEveryRunnableWidth) {
    const auto targets = runnable_targets();
    if (targets.empty()) GTEST_SKIP() << "this CPU has none of SSE4, AVX2, AVX-512: only the scalar kernel runs";
    for (const Case& c : cases()) {
        const Frame scalar = render(c.scene, true);
        ASSERT_EQ(scalar.stats.lanes, 1);
        EXPECT_GT(covered_pixels(scalar.image), scalar.image.pixels().size() / 20) << c.name;
        for (const std::int64_t target : targets) {
            hwy::SetSupportedTargetsForTest(target);
            SCOPED_TRACE(c.name + " on " + hwy::TargetName(target));
            const Frame packets = render(c.scene, false);
            hwy::SetSupportedTargetsForTest(0);
            // The packet kernel ran, at the target's width: not the scalar kernel compared with itself.
            EXPECT_NE(packets.stats.kernel.find("packets"), std::string::npos) << packets.stats.kernel;
            const int expected_lanes = target == HWY_AVX3 ? 16 : target == HWY_AVX2 ? 8 : 4;
            EXPECT_EQ(packets.stats.lanes, expected_lanes);
            expect_same_frame(packets, scalar);
        }
    }
}

TEST(PacketKernel, IsTheSameForAnyThreadCount) {
    if (runnable_targets().empty()) GTEST_SKIP() << "no SIMD target on this CPU";
    Scene scene = engine(true);
    scene.sampling.jitter = true;
    const Frame one = render(scene, false, 1);
    for (const int threads : {2, 5}) {
        SCOPED_TRACE(std::to_string(threads) + " threads");
        expect_same_frame(render(scene, false, threads), one);
    }
}

TEST(PacketKernel, SaysWhyAFrameTakesTheScalarKernel) {
    Scene shadowed = engine(true);
    shadowed.shadows = Shadows{};
    EXPECT_EQ(render(shadowed, false).stats.kernel, "scalar (shadows are not in the packet kernel)");
    Scene cubic = engine(false);
    cubic.filter = Filter::catmull_rom;
    EXPECT_EQ(render(cubic, false).stats.kernel, "scalar (the filter is not trilinear)");
    Scene preintegrated = engine(false);
    preintegrated.classification = Classification::preintegrated;
    EXPECT_EQ(render(preintegrated, false).stats.kernel, "scalar (the classification is not post)");
    EXPECT_EQ(render(engine(false), true).stats.kernel, "scalar (forced)");
}

}  // namespace
}  // namespace volren
