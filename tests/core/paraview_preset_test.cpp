#include <volren/core/paraview_preset.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include <volren/core/error.h>
#include <volren/core/scene.h>
#include <volren/core/scene_file.h>

namespace volren {
namespace {

std::string error_of(const std::string& text) {
    try {
        const auto presets = parse_paraview_presets(text, "p.json");
        to_transfer_function(presets.front(), "p.json");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(ParaviewPreset, MergesColourAndOpacityPositionsExactly) {
    // Colour at 0 and 10, opacity at 0, 4 and 10: the function needs points at 0, 4 and 10, and at 4 the colour
    // is the colour curve's interpolation (0.4 of the way).
    const auto presets = parse_paraview_presets(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 10, 1, 0.5, 0],
                                                    "Points": [0, 0, 0.5, 0, 4, 0.8, 0.5, 0, 10, 1, 0.5, 0]}])",
                                                "p.json");
    const TransferFunction1D function = to_transfer_function(presets.at(0), "p.json");
    ASSERT_EQ(function.points.size(), 3u);
    EXPECT_DOUBLE_EQ(function.points[1].value, 4.0);
    EXPECT_DOUBLE_EQ(function.points[1].rgb.r, 0.4);
    EXPECT_DOUBLE_EQ(function.points[1].rgb.g, 0.2);
    EXPECT_DOUBLE_EQ(function.points[1].alpha, 0.8);
    // Everywhere, the function equals both curves: check between the points too.
    EXPECT_NEAR(function.evaluate(7.0).r, 0.7, 1e-12);
    EXPECT_NEAR(function.evaluate(7.0).a, 0.8 + 0.5 * 0.2, 1e-12);
}

TEST(ParaviewPreset, KeepsAStepAsTwoPointsAtOneValue) {
    const auto presets =
        parse_paraview_presets(R"([{"Name": "step", "RGBPoints": [0, 1, 0, 0, 5, 1, 0, 0, 5, 0, 0, 1, 9, 0, 0, 1],
                                                    "Points": [0, 0.5, 0.5, 0, 9, 0.5, 0.5, 0]}])",
                               "p.json");
    const TransferFunction1D function = to_transfer_function(presets.at(0), "p.json");
    EXPECT_DOUBLE_EQ(function.evaluate(4.999).r, 1.0);
    EXPECT_DOUBLE_EQ(function.evaluate(5.001).b, 1.0);
    EXPECT_DOUBLE_EQ(function.evaluate(5.001).r, 0.0);
}

TEST(ParaviewPreset, ExportThenImportGivesTheSameFunction) {
    TransferFunction1D function;
    function.points = {{0.0, {0.0, 0.1, 0.2}, 0.0},
                       {50.0, {0.3, 0.4, 0.5}, 0.25},
                       {50.0, {1.0, 0.0, 0.0}, 0.75},
                       {200.0, {1.0, 1.0, 1.0}, 1.0}};
    const std::string text = paraview_presets_to_json({to_paraview_preset(function, "mine")});
    const auto presets = parse_paraview_presets(text, "exported.json");
    const TransferFunction1D back = to_transfer_function(find_paraview_preset(presets, "mine", "exported.json"), "x");
    ASSERT_EQ(back.points.size(), function.points.size());
    for (std::size_t n = 0; n < function.points.size(); ++n) {
        EXPECT_EQ(back.points[n].value, function.points[n].value);
        EXPECT_EQ(back.points[n].rgb, function.points[n].rgb);
        EXPECT_EQ(back.points[n].alpha, function.points[n].alpha);
    }
}

TEST(ParaviewPreset, ReadsTheDatasetPresetFile) {
    const auto path = std::filesystem::path(VOLREN_SOURCE_DIR) / "datasets/presets/volren_presets.json";
    const auto presets = read_paraview_presets(path);
    ASSERT_EQ(presets.size(), 2u);
    EXPECT_EQ(find_paraview_preset(presets, "volren cool ramp", path.string()).name, "volren cool ramp");
}

TEST(ParaviewPreset, StrictErrorsNameTheFileAndKey) {
    EXPECT_NE(error_of("[1, 2").find("p.json: invalid JSON"), std::string::npos);
    EXPECT_NE(error_of(R"([{"RGBPoints": [0, 0, 0, 0]}])").find("p.json: [0].Name: is required"), std::string::npos);
    EXPECT_NE(error_of(R"([{"Name": "a"}])").find("p.json: [0].RGBPoints: is required"), std::string::npos);
    EXPECT_NE(
        error_of(R"([{"Name": "a", "RGBPoints": [0, 0, 0]}])").find("[0].RGBPoints: must be a non-empty array of 4"),
        std::string::npos);
    EXPECT_NE(error_of(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 2], "Points": [0, 1, 0.5, 0]}])")
                  .find("[0].RGBPoints: point 0: 2.0 is outside [0, 1]"),
              std::string::npos);
    EXPECT_NE(error_of(R"([{"Name": "a", "RGBPoints": [1, 0, 0, 0, 0, 0, 0, 0], "Points": [0, 1, 0.5, 0]}])")
                  .find("[0].RGBPoints: point 1: positions must be non-decreasing"),
              std::string::npos);
    EXPECT_NE(error_of(R"([{"Name": "a", "ColorSpace": "Lab", "RGBPoints": [0, 0, 0, 0]}])")
                  .find("[0].ColorSpace: 'Lab' is not supported"),
              std::string::npos);
    EXPECT_NE(error_of(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0], "Points": [0, 1, 0.3, 0]}])")
                  .find("[0].Points: point 0: midpoint/sharpness"),
              std::string::npos);
    EXPECT_NE(error_of(R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0]}])").find("preset 'a' has no \"Points\""),
              std::string::npos);
}

TEST(ParaviewPreset, SceneTypeLoadsAndRescalesAPreset) {
    const std::string dir = std::string(VOLREN_SOURCE_DIR) + "/datasets/scenes/";
    const std::string text = R"({"volume": {"generate": "sphere"},
        "transfer_function": {"type": "paraview_preset", "path": "../presets/volren_presets.json",
                              "name": "volren cool ramp", "range": [0, 200], "opacity_unit_distance": 2}})";
    const Scene scene = parse_scene(text, dir + "preset.json");
    ASSERT_EQ(scene.transfer_function.points.size(), 4u);  // 0, 0.35, 0.5, 1 -> 0, 70, 100, 200
    EXPECT_DOUBLE_EQ(scene.transfer_function.points[1].value, 70.0);
    EXPECT_DOUBLE_EQ(scene.transfer_function.points.back().value, 200.0);
    EXPECT_DOUBLE_EQ(scene.transfer_function.opacity_unit_distance, 2.0);
    EXPECT_FALSE(scene.transfer_function_2d);
}

TEST(ParaviewPreset, SceneErrorsNameTheSceneKeyAndThePresetFile) {
    const std::string dir = std::string(VOLREN_SOURCE_DIR) + "/datasets/scenes/";
    const auto error = [&](const std::string& function) {
        try {
            parse_scene(R"({"volume": {"generate": "sphere"}, "transfer_function": )" + function + "}", dir + "s.json");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(error(R"({"type": "paraview_preset"})").find("s.json: transfer_function.path: is required"),
              std::string::npos);
    EXPECT_NE(error(R"({"type": "paraview_preset", "path": "nope.json"})").find("nope.json: cannot open preset file"),
              std::string::npos);
    const std::string several = error(R"({"type": "paraview_preset", "path": "../presets/volren_presets.json"})");
    EXPECT_NE(several.find("transfer_function.path: "), std::string::npos) << several;
    EXPECT_NE(several.find("holds 2 presets: name the one to use"), std::string::npos) << several;
    EXPECT_NE(error(R"({"type": "paraview_preset", "path": "../presets/volren_presets.json", "name": "x"})")
                  .find("no preset named 'x' (the file holds: volren warm bone, volren cool ramp)"),
              std::string::npos);
    EXPECT_NE(error(R"({"type": "paraview_preset", "path": "../presets/volren_presets.json", "name": "volren cool ramp",
                        "range": [5, 1]})")
                  .find("transfer_function.range: must be finite with low < high"),
              std::string::npos);
    EXPECT_NE(error(R"({"type": "paraview_preset", "path": "a.json", "colour": 1})")
                  .find("transfer_function.colour: unknown key"),
              std::string::npos);
}

}  // namespace
}  // namespace volren
