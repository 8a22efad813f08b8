// The viewer's parts that need no window: camera controller, progressive renderer, script reader, histograms.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <volren/core/error.h>
#include <volren/cpu/raycaster.h>
#include <volren/core/scene.h>
#include <volren/core/scene_file.h>

#include "camera_controller.h"
#include "histogram.h"
#include "progressive_renderer.h"
#include "viewer_script.h"

namespace volren::viewer {
namespace {

Scene small_scene(const std::string& camera = R"({"azimuth": 30, "elevation": 20, "zoom": 1})") {
    Scene scene = parse_scene(R"({"volume": {"generate": "sphere", "dims": [24, 24, 24]},
        "transfer_function": {"points": [{"value": 0, "alpha": 0}, {"value": 255, "rgb": [1, 0.5, 0.2], "alpha": 0.8}]},
        "shading": {"model": "phong"}, "camera": )" +
                                  camera + R"(, "image": {"width": 96, "height": 64}})",
                              "");
    scene.volume = std::make_shared<const Volume>(load_scene_volume(scene.volume_source));
    return scene;
}

TEST(CameraController, OrbitAndZoomKeepTheOrbitForm) {
    CameraController controller(small_scene());
    controller.orbit(15, 10);
    controller.zoom(2);
    const OrbitView view = std::get<OrbitView>(controller.setting());
    EXPECT_DOUBLE_EQ(view.azimuth, 45);
    EXPECT_DOUBLE_EQ(view.elevation, 30);
    EXPECT_DOUBLE_EQ(view.zoom, 2);
    controller.orbit(0, 200);  // clamped short of the pole
    EXPECT_LT(std::get<OrbitView>(controller.setting()).elevation, 90.0);
    controller.reset();
    EXPECT_DOUBLE_EQ(std::get<OrbitView>(controller.setting()).azimuth, 30);
}

TEST(CameraController, PanMovesCameraAndTargetAlike) {
    CameraController controller(small_scene());
    const Camera before = controller.camera();
    controller.pan(0.5, 0.0);
    const Camera after = std::get<Camera>(controller.setting());  // an explicit camera from now on
    const glm::dvec3 moved = after.position - before.position;
    EXPECT_NEAR(glm::length(moved), 0.5 * before.height, 1e-9);
    EXPECT_NEAR(glm::length((after.look_at - before.look_at) - moved), 0.0, 1e-9);
    EXPECT_NEAR(glm::dot(moved, before.look_at - before.position), 0.0, 1e-9);  // across the view
}

TEST(CameraController, OrbitOfAnExplicitCameraKeepsItsDistanceAndTarget) {
    CameraController controller(small_scene(
        R"({"projection": "perspective", "position": [40, 0, 5], "look_at": [12, 12, 12], "up": [0, 0, 1]})"));
    const Camera before = controller.camera();
    controller.orbit(37, -12);
    const Camera after = controller.camera();
    EXPECT_EQ(after.look_at, before.look_at);
    EXPECT_NEAR(glm::length(after.position - after.look_at), glm::length(before.position - before.look_at), 1e-9);
    EXPECT_GT(glm::length(after.position - before.position), 1.0);
}

TEST(ProgressiveRenderer, RefinesToTheFullFrameOfTheRaycaster) {
    const Scene scene = small_scene();
    ProgressiveRenderer renderer(1);
    renderer.set_scene(std::make_shared<const Scene>(scene));
    const Camera camera = resolve_camera(scene);
    const std::uint64_t generation = renderer.request(camera, scene.image, false);
    std::vector<int> divisors;
    std::optional<ProgressiveFrame> last;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!renderer.finished() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ASSERT_TRUE(renderer.finished());
    last = renderer.take_frame();
    ASSERT_TRUE(last);
    EXPECT_EQ(last->generation, generation);
    EXPECT_EQ(last->divisor, 1);
    // The full-quality frame is the raycaster's frame, bit for bit.
    const Image direct = CpuRaycaster(scene).render(camera, scene.image);
    EXPECT_EQ(last->image.pixels(), direct.pixels());
    EXPECT_FALSE(renderer.error());
}

TEST(ProgressiveRenderer, InteractingRendersTheCoarseLevelOnly) {
    const Scene scene = small_scene();
    ProgressiveRenderer renderer(1);
    renderer.set_scene(std::make_shared<const Scene>(scene));
    renderer.request(resolve_camera(scene), scene.image, true);
    std::optional<ProgressiveFrame> frame;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!frame && std::chrono::steady_clock::now() < deadline) {
        frame = renderer.take_frame();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->divisor, 4);  // nothing timed yet for this scene: the first coarse level is 1/4
    EXPECT_EQ(frame->image.width(), scene.image.width / 4);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_FALSE(renderer.take_frame());  // and no refinement while interacting
    EXPECT_FALSE(renderer.finished());
}

TEST(ProgressiveRenderer, ANewRequestSupersedesTheOldOne) {
    const Scene scene = small_scene();
    ProgressiveRenderer renderer(1);
    renderer.set_scene(std::make_shared<const Scene>(scene));
    Camera camera = resolve_camera(scene);
    renderer.request(camera, scene.image, false);
    camera.position += glm::dvec3(1, 0, 0);
    const std::uint64_t second = renderer.request(camera, scene.image, false);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!renderer.finished() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const auto frame = renderer.take_frame();
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->generation, second);
    EXPECT_EQ(frame->image.pixels(), CpuRaycaster(scene).render(camera, scene.image).pixels());
}

TEST(Histograms, CountEveryFiniteVoxelOnce) {
    const Scene scene = small_scene();
    const Histograms h = compute_histograms(*scene.volume, GradientOperator::central);
    std::uint64_t values = 0, pairs = 0;
    for (auto c : h.value)
        values += c;
    for (auto c : h.value_gradient)
        pairs += c;
    EXPECT_EQ(values, scene.volume->voxel_count());
    EXPECT_EQ(pairs, scene.volume->voxel_count());
    EXPECT_EQ(h.value_min, 0.0);
    EXPECT_EQ(h.value_max, 255.0);
    EXPECT_GT(h.gradient_max, 0.0);
}

std::string script_error(const std::string& text) {
    const auto path = std::filesystem::path(testing::TempDir()) / "script.json";
    std::ofstream(path) << text;
    try {
        read_script(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(ViewerScript, ReadsActionsAndNamesTheBadOne) {
    const auto path = std::filesystem::path(testing::TempDir()) / "good.json";
    std::ofstream(path) << R"([{"action": "orbit", "azimuth": 10, "at": 0.5}, {"action": "set_tf_point", "index": 1,
                               "rgb": [1, 0, 0]}, {"action": "set", "key": "sampling.step", "value": 0.25}, {"action": "quit"}])";
    const auto actions = read_script(path);
    ASSERT_EQ(actions.size(), 4u);
    EXPECT_DOUBLE_EQ(actions[0].a, 10.0);
    EXPECT_DOUBLE_EQ(*actions[0].at, 0.5);
    EXPECT_EQ(*actions[1].rgb, glm::dvec3(1, 0, 0));
    EXPECT_EQ(actions[2].json_value, "0.25");
    EXPECT_NE(script_error(R"([{"action": "spin"}])").find("script.json: [0].action: unknown action 'spin'"),
              std::string::npos);
    EXPECT_NE(script_error(R"([{"action": "zoom"}])").find("[0].factor: is required"), std::string::npos);
    EXPECT_NE(script_error(R"([{"action": "zoom", "factor": 2, "speed": 1}])").find("[0].speed: unknown key"),
              std::string::npos);
    EXPECT_NE(script_error(R"([{"action": "quit", "at": -1}])").find("[0].at: must not be negative"),
              std::string::npos);
    EXPECT_NE(script_error(R"({"action": "quit"})").find("a JSON array of actions"), std::string::npos);
    EXPECT_NE(script_error("[").find("invalid JSON"), std::string::npos);
    EXPECT_NE(script_error(R"([{"action": "drag", "button": "up", "from": [0, 0], "to": [1, 1]}])")
                  .find("[0].button: must be \"left\", \"right\" or \"middle\""),
              std::string::npos);
    EXPECT_NE(script_error(R"([{"action": "click", "button": "left", "position": [1]}])")
                  .find("[0].position: must be [x, y]"),
              std::string::npos);
}

}  // namespace
}  // namespace volren::viewer
