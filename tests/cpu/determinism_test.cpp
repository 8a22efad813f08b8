// Determinism of the CPU raycaster on the bundled default scene (the MNI ICBM152 T1 head): for every
// classification, repeated renders with 1, 2 and 7 threads, each from a freshly constructed CpuRaycaster, give
// bit-identical pixels and identical sample counts.

#include <volren/cpu/raycaster.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include <volren/core/scene.h>
#include <volren/core/scene_file.h>

namespace volren {
namespace {

const Scene& default_scene() {
    // Loaded once per process; each render below still builds its own CpuRaycaster from it.
    static const Scene scene = [] {
        Scene loaded = load_scene(std::filesystem::path(VOLREN_SOURCE_DIR) / "datasets/scenes/default.json");
        loaded.image.width = 96;
        loaded.image.height = 96;
        return loaded;
    }();
    return scene;
}

struct Frame {
    Image image;
    RenderStats stats;
};

Frame render_fresh(const Scene& scene, int threads) {
    const CpuRaycaster raycaster(scene);
    Frame frame{Image(), {}};
    frame.image =
        raycaster.render(resolve_camera(scene), scene.image, {.threads = threads, .progress = {}}, &frame.stats);
    return frame;
}

class Determinism : public ::testing::TestWithParam<Classification> {};

TEST_P(Determinism, DefaultSceneIsBitIdenticalAcrossThreadCountsAndRuns) {
    Scene scene = default_scene();
    scene.classification = GetParam();
    ASSERT_TRUE(scene.volume);

    const Frame reference = render_fresh(scene, 1);
    ASSERT_EQ(reference.image.width(), 96);
    ASSERT_EQ(reference.image.height(), 96);
    ASSERT_GT(reference.stats.samples, 0u);
    const std::size_t bytes = reference.image.pixels().size() * sizeof(reference.image.pixels()[0]);

    // Something is visible, so the comparison below is not between two empty images.
    bool any_visible = false;
    for (const auto& pixel : reference.image.pixels())
        any_visible = any_visible || pixel.a > 0.0f;
    EXPECT_TRUE(any_visible);

    for (int threads : {1, 2, 7}) {
        for (int run = 0; run < 2; ++run) {
            const Frame frame = render_fresh(scene, threads);
            SCOPED_TRACE(std::string(to_string(GetParam())) + ", " + std::to_string(threads) + " threads, run " +
                         std::to_string(run));
            ASSERT_EQ(frame.image.pixels().size(), reference.image.pixels().size());
            EXPECT_EQ(std::memcmp(frame.image.pixels().data(), reference.image.pixels().data(), bytes), 0);
            EXPECT_EQ(frame.stats.samples, reference.stats.samples);
            EXPECT_EQ(frame.stats.rays, reference.stats.rays);
            EXPECT_EQ(frame.stats.samples_skipped, reference.stats.samples_skipped);
            EXPECT_EQ(frame.stats.rays_terminated_early, reference.stats.rays_terminated_early);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(AllClassifications, Determinism,
                         ::testing::Values(Classification::pre, Classification::pre_grey, Classification::post,
                                           Classification::preintegrated),
                         [](const ::testing::TestParamInfo<Classification>& info) {
                             return std::string(to_string(info.param));
                         });

}  // namespace
}  // namespace volren
