#include <volren/core/scene_writer.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <volren/cpu/raycaster.h>
#include <volren/core/scene.h>
#include <volren/core/scene_file.h>

#include "support/image_checks.h"
#include "support/scene_fields.h"

namespace volren {
namespace {

std::string read_text(const std::filesystem::path& path) {
    std::ifstream file(path);
    std::stringstream text;
    text << file.rdbuf();
    return text.str();
}

// The written scene, read back, equals the parsed input in every field (tests/support/scene_fields.h compares them
// by hand, not through the writer); and writing it again gives the same text. Returns the parsed input.
Scene expect_round_trip(const std::string& text, const std::filesystem::path& path) {
    const Scene parsed = parse_scene(text, path);
    const std::filesystem::path destination = std::filesystem::path(testing::TempDir()) / "sub" / "written.json";
    std::filesystem::create_directories(destination.parent_path());
    const std::string written = scene_to_json(parsed, destination);
    const Scene reparsed = parse_scene(written, destination);
    const test::SceneFieldDifferences differences(parsed, reparsed);
    EXPECT_TRUE(differences.differing().empty()) << path << ": fields lost or changed by the writer:\n"
                                                 << differences.report() << written;
    EXPECT_EQ(scene_to_json(reparsed, destination), written) << path;
    return parsed;
}

TEST(SceneWriter, EveryDatasetSceneRoundTrips) {
    int scenes = 0;
    for (const auto& entry :
         std::filesystem::directory_iterator(std::filesystem::path(VOLREN_SOURCE_DIR) / "datasets/scenes")) {
        SCOPED_TRACE(entry.path().string());
        expect_round_trip(read_text(entry.path()), entry.path());
        ++scenes;
    }
    EXPECT_GE(scenes, 5);
}

// Between them these inputs set every field of a Scene to something other than its default (asserted at the end),
// so a field the writer drops or changes comes back as its default and fails the comparison.
TEST(SceneWriter, EveryKindOfSettingRoundTrips) {
    const std::filesystem::path dir = std::filesystem::path(VOLREN_SOURCE_DIR) / "tests/cli/data";
    std::vector<Scene> inputs;
    // Raw volume, explicit perspective camera, a step point, light direction, non-default everything.
    inputs.push_back(
        expect_round_trip(R"({"volume": {"raw": "a.raw", "dims": [4, 5, 6], "type": "uint16", "spacing": [0.5, 1, 2],
                                     "origin": [1, 2, 3], "endian": "big", "offset": 16},
        "transfer_function": {"type": "1d", "opacity_unit_distance": 2.5,
                              "points": [{"value": 0, "rgb": [0, 0, 0], "alpha": 0},
                                         {"value": 100, "rgb": [0.1, 0.2, 0.3], "alpha": 0.1, "step": true},
                                         {"value": 255, "rgb": [1, 0.5, 0.25], "alpha": 0.5}]},
        "classification": "preintegrated", "preintegration": {"resolution": 64}, "optics": "absorption",
        "shading": {"model": "phong", "ambient": 0.1, "diffuse": 0.6, "specular": 0.2, "shininess": 8, "light": [0, 3, 4]},
        "gradient": "zucker_hummel", "filter": "catmull_rom",
        "sampling": {"step": 0.3, "early_termination": 0.95, "empty_space_skipping": false, "jitter": true},
        "gl": {"framebuffer": "rgba16f", "interpolate_slices": true},
        "camera": {"projection": "perspective", "position": [0, -5, 0.1], "look_at": [0.5, 0, 0], "up": [0, 0, 1], "fov_y": 40},
        "image": {"width": 64, "height": 32, "background": [0.1, 0.2, 0.3]}})",
                          dir / "full.json"));
    inputs.push_back(
        expect_round_trip(R"({"volume": {"generate": "ramp", "dims": [8, 8, 8], "axis": 2, "type": "float32",
                                     "spacing": [0.5, 0.5, 2], "origin": [1, -2, 3]},
        "transfer_function": {"type": "2d", "opacity_unit_distance": 3,
                              "widgets": [{"shape": "triangle", "value": [10, 20], "gradient_magnitude": [0, 5],
                                           "rgb": [1, 0, 0], "alpha": 0.5},
                                          {"value": [30, 40], "gradient_magnitude": [1, 2]}]},
        "shading": "none", "camera": {"projection": "orthographic", "position": [1, 2, 3], "look_at": [0, 0, 0], "height": 7},
        "classification": "pre"})",
                          dir / "widgets.json"));
    inputs.push_back(expect_round_trip(R"({"volume": {"generate": "constant", "value": 7},
        "transfer_function": {"type": "isovalue_contours",
                              "surfaces": [{"value": 7, "rgb": [0.5, 0.25, 1], "width": 2, "alpha": 0.3}]},
        "camera": {"azimuth": -10, "elevation": 80, "zoom": 2, "projection": "perspective", "fov_y": 20},
        "optics": "emission"})",
                                       dir / "iso.json"));
    inputs.push_back(expect_round_trip(R"({"volume": {"generate": "sphere"},
        "transfer_function": {"type": "region_boundaries",
                              "materials": [{"value": 1, "alpha": 0.25}, {"value": 2, "rgb": [0, 1, 0]}]},
        "classification": "pre_grey", "shadows": {"quality": "low"}})",
                                       dir / "regions.json"));
    inputs.push_back(expect_round_trip(R"({"volume": {"path": "head.nii.gz", "time": 2},
        "transfer_function": {"type": "1d", "points": [{"value": 0, "alpha": 0}, {"value": 255, "alpha": 0.5}]},
        "sampling": {"max_error": 0.004, "early_termination": 0.995}})",
                                       dir / "budget.json"));
    // Cropping and clipping (issue 18): the crop box and two planes, the normals as the parser leaves them (unit).
    inputs.push_back(expect_round_trip(R"({"volume": {"generate": "sphere"},
        "transfer_function": {"type": "1d", "points": [{"value": 0, "alpha": 0}, {"value": 255, "alpha": 0.5}]},
        "crop": {"min": [4, 5.5, -1], "max": [40, 50, 60.25]},
        "clip_planes": [{"point": [10, 20, 30], "normal": [0.6, 0, 0.8]}, {"point": [1, 2, 3], "normal": [0, -1, 0]}]})",
                                       dir / "cut.json"));
    // VTK's blend modes: the isosurface values and the average's range (issue 18).
    inputs.push_back(expect_round_trip(R"({"volume": {"generate": "sphere"},
        "transfer_function": {"type": "1d", "points": [{"value": 0, "alpha": 0}, {"value": 255, "alpha": 0.5}]},
        "optics": "isosurface", "isosurface": {"values": [40, 120.5]}})",
                                       dir / "iso_blend.json"));
    inputs.push_back(expect_round_trip(R"({"volume": {"generate": "sphere"},
        "transfer_function": {"type": "1d", "points": [{"value": 0, "alpha": 0}, {"value": 255, "alpha": 0.5}]},
        "optics": "average_intensity", "average_intensity": {"range": [10, 200]}})",
                                       dir / "average.json"));
    // Gradient opacity (issue 18): its points (a magnitude and a factor each).
    inputs.push_back(expect_round_trip(R"({"volume": {"generate": "sphere"},
        "transfer_function": {"type": "1d", "points": [{"value": 0, "alpha": 0}, {"value": 255, "alpha": 0.5}]},
        "gradient_opacity": {"points": [{"value": 0.5, "alpha": 0.25}, {"value": 40.75, "alpha": 0.5}]}})",
                                       dir / "gradient_opacity.json"));
    // A DICOM directory with the series picked out of several, for a GL renderer (one that renders this scene: the
    // parser refuses a renderer its settings are unsupported by, renderer_capabilities.h).
    inputs.push_back(expect_round_trip(R"({"volume": {"path": "ct", "series": "1.2.826.0.1.3680043.2.1125.7"},
        "transfer_function": {"type": "1d", "points": [{"value": -1000, "alpha": 0}, {"value": 3000, "alpha": 1}]},
        "renderer": "glray"})",
                                       dir / "series.json"));
    // Every field compared is set away from its default by some input. The shape of the scene (which variant
    // alternative, which optional set, how many list elements) is the default's too, by construction.
    std::set<std::string> compared, set_away_from_default;
    for (const Scene& input : inputs) {
        const test::SceneFieldDifferences from_default(test::defaults_shaped_like(input), input);
        compared.insert(from_default.compared().begin(), from_default.compared().end());
        set_away_from_default.insert(from_default.differing().begin(), from_default.differing().end());
    }
    const auto is_shape = [](const std::string& name) {
        for (const char* suffix : {".set", ".alternative", ".size"})
            if (name.ends_with(suffix)) return true;
        return false;
    };
    for (const std::string& name : compared)
        if (!is_shape(name)) {
            EXPECT_TRUE(set_away_from_default.contains(name)) << name << " is default in every input";
        }
    EXPECT_GE(compared.size(), 60u);  // the comparison reached every section of the scene
}

TEST(SceneWriter, AWrittenSceneRendersIdentically) {
    const std::string text = R"({"volume": {"generate": "engine_like", "dims": [48, 48, 24]},
        "transfer_function": {"type": "1d", "points": [{"value": 0, "alpha": 0}, {"value": 100, "rgb": [0.9, 0.6, 0.4], "alpha": 0.05},
                                                      {"value": 200, "rgb": [0.7, 0.8, 1], "alpha": 0.8}]},
        "shading": {"model": "phong"}, "gradient": "sobel", "camera": {"azimuth": 37.5, "elevation": 21.25, "zoom": 1.1},
        "image": {"width": 48, "height": 40, "background": [0.05, 0.05, 0.08]}})";
    Scene scene = parse_scene(text, "");
    scene.volume = std::make_shared<const Volume>(load_scene_volume(scene.volume_source));
    const auto destination = std::filesystem::path(testing::TempDir()) / "rendered.json";
    Scene written = parse_scene(scene_to_json(scene, destination), destination);
    written.volume = std::make_shared<const Volume>(load_scene_volume(written.volume_source));
    const Image a = render_cpu(scene), b = render_cpu(written);
    ASSERT_EQ(a.width(), b.width());
    EXPECT_EQ(test::max_abs_difference(a, b), 0.0);  // the same scene and build: bit-identical
}

TEST(SceneWriter, VolumePathsAreRelativeToTheWrittenFile) {
    Scene scene = parse_scene(
        R"({"volume": {"path": "../mni152_t1_1mm.nii.gz"}, "transfer_function": {"points": [{"value": 0}]}})",
        std::filesystem::path(VOLREN_SOURCE_DIR) / "datasets/scenes/x.json");
    const std::string text = scene_to_json(scene, std::filesystem::path(VOLREN_SOURCE_DIR) / "tests/viewer/saved.json");
    EXPECT_NE(text.find("\"path\": \"../../datasets/mni152_t1_1mm.nii.gz\""), std::string::npos) << text;
}

}  // namespace
}  // namespace volren
