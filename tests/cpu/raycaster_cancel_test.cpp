// RenderOptions::cancel: a frame abandoned by the caller stops at the next tile.
#include <atomic>

#include <gtest/gtest.h>

#include <volren/cpu/raycaster.h>
#include <volren/core/scene.h>
#include <volren/core/scene_file.h>

namespace volren {
namespace {

Scene sphere_scene() {
    Scene scene = parse_scene(R"({"volume": {"generate": "sphere", "dims": [32, 32, 32]},
        "transfer_function": {"points": [{"value": 0, "alpha": 0}, {"value": 255, "rgb": [1, 1, 1], "alpha": 1}]},
        "image": {"width": 256, "height": 256, "background": [0.5, 0.5, 0.5]}})",
                              "");
    scene.volume = std::make_shared<const Volume>(load_scene_volume(scene.volume_source));
    return scene;
}

TEST(RaycasterCancel, AFlagSetBeforeTheFrameSkipsEveryTile) {
    const Scene scene = sphere_scene();
    const CpuRaycaster raycaster(scene);
    const std::atomic<bool> cancel{true};
    RenderOptions options;
    options.cancel = &cancel;
    RenderStats stats;
    const Image image = raycaster.render(resolve_camera(scene), scene.image, options, &stats);
    EXPECT_EQ(stats.rays, 0u);
    // No tile rendered: not even the background was composited.
    for (const glm::vec4& pixel : image.pixels())
        ASSERT_EQ(pixel, glm::vec4(0.0f));
}

TEST(RaycasterCancel, AFlagSetDuringTheFrameStopsItEarly) {
    const Scene scene = sphere_scene();
    const CpuRaycaster raycaster(scene);
    std::atomic<bool> cancel{false};
    RenderOptions options;
    options.threads = 1;  // tiles in order: the flag is set after the first one
    options.cancel = &cancel;
    int calls = 0;
    options.progress = [&](double) {
        ++calls;
        cancel = true;
    };
    RenderStats stats;
    raycaster.render(resolve_camera(scene), scene.image, options, &stats);
    EXPECT_EQ(calls, 1);  // 64 tiles, one rendered
    RenderStats full;
    raycaster.render(resolve_camera(scene), scene.image, {}, &full);
    EXPECT_LT(stats.rays, full.rays);
}

TEST(RaycasterCancel, AnUnsetFlagChangesNothing) {
    const Scene scene = sphere_scene();
    const CpuRaycaster raycaster(scene);
    const std::atomic<bool> cancel{false};
    RenderOptions options;
    options.cancel = &cancel;
    const Image with_flag = raycaster.render(resolve_camera(scene), scene.image, options);
    const Image without = raycaster.render(resolve_camera(scene), scene.image);
    EXPECT_EQ(with_flag.pixels(), without.pixels());
}

}  // namespace
}  // namespace volren
