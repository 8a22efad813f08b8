#include <volren/core/scene.h>
#include <volren/core/scene_file.h>

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <volren/core/error.h>

namespace volren {
namespace {

// Passes when text contains part; prints both otherwise.
::testing::AssertionResult contains(const std::string& text, const std::string& part) {
    if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

const char* full_scene = R"({
  "volume": {"raw": "a.raw", "dims": [4, 5, 6], "type": "uint16", "spacing": [0.5, 1, 2], "origin": [1, 2, 3],
             "endian": "big", "offset": 16},
  "transfer_function": {"type": "1d", "opacity_unit_distance": 2.5,
                        "points": [{"value": 0, "rgb": [0, 0, 0], "alpha": 0},
                                   {"value": 255, "rgb": [1, 0.5, 0.25], "alpha": 0.5}]},
  "classification": "post",
  "shading": {"model": "phong", "ambient": 0.1, "diffuse": 0.6, "specular": 0.2, "shininess": 8, "light": [0, 0, 2]},
  "gradient": "sobel",
  "filter": "nearest",
  "sampling": {"step": 0.25, "early_termination": 0.95},
  "camera": {"projection": "perspective", "position": [0, -5, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov_y": 40},
  "image": {"width": 64, "height": 32, "background": [0.1, 0.2, 0.3]},
  "renderer": "cpu"
})";

std::string error_of(const std::string& text, std::vector<std::string> overrides = {}) {
    try {
        parse_scene(text, "dir/scene.json", overrides);
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

TEST(Scene, ParsesEveryField) {
    const Scene scene = parse_scene(full_scene, "dir/scene.json");
    const auto& raw = std::get<RawVolumeDescription>(scene.volume_source);
    EXPECT_EQ(raw.path, std::filesystem::path("dir/a.raw"));
    EXPECT_EQ(raw.dims, glm::ivec3(4, 5, 6));
    EXPECT_EQ(raw.type, ScalarType::uint16);
    EXPECT_EQ(raw.spacing, glm::dvec3(0.5, 1, 2));
    EXPECT_EQ(raw.origin, glm::dvec3(1, 2, 3));
    EXPECT_EQ(raw.endian, Endian::big);
    EXPECT_EQ(raw.offset, 16u);
    EXPECT_EQ(scene.transfer_function.opacity_unit_distance, 2.5);
    ASSERT_EQ(scene.transfer_function.points.size(), 2u);
    EXPECT_EQ(scene.transfer_function.points[1].rgb, glm::dvec3(1, 0.5, 0.25));
    ASSERT_TRUE(scene.shading);
    EXPECT_FALSE(scene.shading->headlight);
    EXPECT_EQ(scene.shading->light_direction, glm::dvec3(0, 0, 1));
    EXPECT_EQ(scene.shading->shininess, 8.0);
    EXPECT_EQ(scene.gradient, GradientOperator::sobel);
    EXPECT_EQ(scene.filter, Filter::nearest);
    EXPECT_EQ(scene.sampling.step, 0.25);
    EXPECT_EQ(scene.sampling.early_termination, 0.95);
    const auto& camera = std::get<Camera>(scene.camera);
    EXPECT_EQ(camera.projection, Projection::perspective);
    EXPECT_EQ(camera.fov_y, 40.0);
    EXPECT_EQ(scene.image.width, 64);
    EXPECT_EQ(scene.image.background, glm::dvec3(0.1, 0.2, 0.3));
}

TEST(Scene, DefaultsAndOrbitCamera) {
    const Scene scene = parse_scene(R"({"volume": {"generate": "sphere", "dims": [8, 8, 8]},
        "transfer_function": {"points": [{"value": 0, "rgb": [1, 1, 1], "alpha": 0.1}]},
        "camera": {"azimuth": 10, "elevation": -30, "zoom": 2}})",
                                    "s.json");
    EXPECT_FALSE(scene.shading);
    EXPECT_EQ(scene.filter, Filter::trilinear);
    EXPECT_EQ(scene.sampling.step, 0.5);
    EXPECT_EQ(scene.image.width, 512);
    EXPECT_EQ(std::get<OrbitView>(scene.camera).zoom, 2.0);
    EXPECT_EQ(std::get<VolumeFromGenerator>(scene.volume_source).options.dims, glm::ivec3(8));
}

TEST(Scene, OverridesSetNestedValuesBeforeValidation) {
    const Scene scene = parse_scene(
        full_scene, "dir/scene.json",
        std::vector<std::string>{"sampling.step=0.125", "gradient=central", "transfer_function.points.1.alpha=0.75",
                                 "image.background=[0,0,0]", "shading=none"});
    EXPECT_EQ(scene.sampling.step, 0.125);
    EXPECT_EQ(scene.gradient, GradientOperator::central);
    EXPECT_EQ(scene.transfer_function.points[1].alpha, 0.75);
    EXPECT_FALSE(scene.shading);
    EXPECT_TRUE(contains(error_of(full_scene, {"sampling.step=-1"}), "sampling.step"));
    EXPECT_TRUE(contains(error_of(full_scene, {"transfer_function.points.9.alpha=1"}), "past the end"));
    EXPECT_TRUE(contains(error_of(full_scene, {"novalue"}), "key.path=value"));
}

TEST(Scene, ErrorsNameTheFileAndKey) {
    const std::string base = R"({"volume": {"generate": "sphere"}, "transfer_function": {"points": [{"value": 0}]}})";
    auto with = [&](const std::string& extra) { return base.substr(0, base.size() - 1) + ", " + extra + "}"; };
    EXPECT_TRUE(contains(error_of(with(R"("camera": {"fovy": 30})")), "dir/scene.json: camera.fovy: unknown key"));
    EXPECT_TRUE(contains(error_of(with(R"("sampling": {"step": 0})")), "sampling.step: 0 is out of range"));
    EXPECT_TRUE(contains(error_of(with(R"("sampling": {"early_termination": 1.5})")), "sampling.early_termination"));
    EXPECT_TRUE(contains(error_of(with(R"("image": {"width": 10.5})")), "image.width: must be an integer"));
    EXPECT_TRUE(contains(error_of(with(R"("image": {"background": [0, 2, 0]})")), "image.background"));
    EXPECT_TRUE(contains(error_of(with(R"("filter": "cubic")")), "filter: unknown filter 'cubic'"));
    EXPECT_TRUE(contains(error_of(with(R"("gradient": "prewitt")")), "gradient: unknown gradient operator"));
    EXPECT_TRUE(
        contains(error_of(with(R"("classification": "pre_colour")")), "classification: unknown classification"));
    EXPECT_TRUE(contains(error_of(with(R"("renderer": "gl9")")), "renderer: unknown renderer 'gl9'"));
    EXPECT_TRUE(contains(error_of(with(R"("shading": {"ambient": -0.1})")), "shading.ambient"));
    EXPECT_TRUE(contains(error_of(with(R"("shading": {"light": [0, 0, 0]})")), "shading.light"));
    EXPECT_TRUE(contains(error_of(with(R"("camera": {"elevation": 91})")), "camera.elevation"));
    EXPECT_TRUE(contains(error_of(with(R"("camera": {"position": [0,0,1], "look_at": [0,0,1], "height": 1})")),
                         "camera.look_at"));
    EXPECT_TRUE(contains(error_of(with(R"("camera": {"position": [0,0,1], "look_at": [0,0,0]})")), "camera.height"));
    EXPECT_TRUE(contains(error_of(with(R"("extra": 1)")), "extra: unknown key"));
    EXPECT_TRUE(contains(error_of(R"({"transfer_function": {"points": [{"value": 0}]}})"), "volume: is required"));
    EXPECT_TRUE(
        contains(error_of(R"({"volume": {"generate": "cube"}, "transfer_function": {"points": [{"value": 0}]}})"),
                 "volume.generate: unknown generator 'cube'"));
    EXPECT_TRUE(contains(
        error_of(R"({"volume": {"raw": "x", "dims": [0, 1, 1]}, "transfer_function": {"points": [{"value": 0}]}})"),
        "volume.dims"));
    EXPECT_TRUE(
        contains(error_of(R"({"volume": {"path": "x", "raw": "y"}, "transfer_function": {"points": [{"value": 0}]}})"),
                 "exactly one"));
    EXPECT_TRUE(contains(error_of(R"({"volume": {"generate": "sphere"}, "transfer_function": {"points": [
                               {"value": 5}, {"value": 1}]}})"),
                         "transfer_function.points.1.value: points must be sorted"));
    EXPECT_TRUE(contains(error_of(R"({"volume": {"generate": "sphere"}, "transfer_function": {"points": [
                               {"value": 0, "alpha": 1.5}]}})"),
                         "transfer_function.points.0.alpha"));
    EXPECT_TRUE(
        contains(error_of(R"({"volume": {"generate": "sphere"}, "transfer_function": {"opacity_unit_distance": 0,
                               "points": [{"value": 0}]}})"),
                 "transfer_function.opacity_unit_distance"));
    EXPECT_TRUE(contains(error_of("{\"volume\": "), "dir/scene.json: invalid JSON"));
    // Cropping and clipping (issue 18).
    EXPECT_TRUE(contains(error_of(with(R"("crop": {"min": [0, 0, 0]})")), "crop.max: is required"));
    EXPECT_TRUE(contains(error_of(with(R"("crop": {"min": [0, 5, 0], "max": [9, 5, 9]})")),
                         "crop.max: must exceed 'min' on every axis"));
    EXPECT_TRUE(
        contains(error_of(with(R"("crop": {"min": [0, 0, 0], "max": [1, 1, 1], "lo": 0})")), "crop.lo: unknown key"));
    EXPECT_TRUE(contains(error_of(with(R"("clip_planes": [{"point": [0, 0, 0], "normal": [0, 0, 0]}])")),
                         "clip_planes.0.normal: must be non-zero"));
    EXPECT_TRUE(
        contains(error_of(with(R"("clip_planes": [{"normal": [0, 0, 1]}])")), "clip_planes.0.point: is required"));
    EXPECT_TRUE(contains(error_of(with(R"("clip_planes": {"point": [0, 0, 0]})")), "clip_planes: must be an array"));
    std::string seven = "[";
    for (int n = 0; n < 7; ++n)
        seven += std::string(n ? "," : "") + R"({"point": [0, 0, 0], "normal": [1, 0, 0]})";
    EXPECT_TRUE(contains(error_of(with("\"clip_planes\": " + seven + "]")), "clip_planes: at most 6 planes (7 given)"));
}

TEST(Scene, CropAndClipPlanesAreReadWithUnitNormals) {
    const Scene scene =
        parse_scene(R"({"volume": {"generate": "sphere"}, "transfer_function": {"points": [{"value": 0}]},
        "crop": {"min": [1, 2, 3], "max": [4, 5, 6]}, "clip_planes": [{"point": [7, 8, 9], "normal": [0, 3, 4]}]})",
                    "scene.json", {});
    ASSERT_TRUE(scene.cut.crop.has_value());
    EXPECT_EQ(scene.cut.crop->min, glm::dvec3(1, 2, 3));
    EXPECT_EQ(scene.cut.crop->max, glm::dvec3(4, 5, 6));
    ASSERT_EQ(scene.cut.clip_planes.size(), 1u);
    EXPECT_EQ(scene.cut.clip_planes[0].point, glm::dvec3(7, 8, 9));
    EXPECT_NEAR(scene.cut.clip_planes[0].normal.y, 0.6, 1e-15);  // (0, 3, 4) / 5
    EXPECT_NEAR(scene.cut.clip_planes[0].normal.z, 0.8, 1e-15);
}

// "time" picks a frame of a time series; only a file source takes it, and the loader (not the parser) knows the
// frame count (tests/core/volume_io_test.cpp checks the range errors).
TEST(Scene, VolumeTimeSelectsAFrame) {
    const std::string tf = R"(, "transfer_function": {"points": [{"value": 0}]}})";
    const Scene scene = parse_scene(R"({"volume": {"path": "fmri.nii.gz", "time": 7})" + tf, "dir/scene.json");
    EXPECT_EQ(std::get<VolumeFromFile>(scene.volume_source).time_frame, 7);
    EXPECT_EQ(std::get<VolumeFromFile>(parse_scene(R"({"volume": {"path": "a.nii"})" + tf, "d/s.json").volume_source)
                  .time_frame,
              -1);
    EXPECT_TRUE(contains(error_of(R"({"volume": {"path": "a.nii", "time": -1})" + tf), "volume.time"));
    EXPECT_TRUE(
        contains(error_of(R"({"volume": {"path": "a.nii", "time": 1.5})" + tf), "volume.time: must be an integer"));
    EXPECT_TRUE(contains(error_of(R"({"volume": {"generate": "sphere", "time": 0})" + tf), "volume.time: unknown key"));
}

TEST(Scene, MissingFileIsAnError) {
    try {
        load_scene("/nonexistent/scene.json");
        FAIL();
    } catch (const Error& e) {
        EXPECT_TRUE(contains(e.what(), "/nonexistent/scene.json"));
    }
}

}  // namespace
}  // namespace volren
