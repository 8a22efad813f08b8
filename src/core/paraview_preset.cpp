#include <volren/core/paraview_preset.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <volren/core/error.h>

#include "io_common.h"
#include "scene_paraview_preset.h"

namespace volren {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& where, const std::string& problem) {
    throw Error(io::one_line(where + ": " + problem));
}

// A flat array of finite numbers, `stride` per point, the positions (every stride-th number) non-decreasing.
std::vector<double> read_points(const json& object, const std::string& key, std::size_t stride,
                                const std::string& where) {
    const json& array = object[key];
    const std::string at = where + "." + key;
    if (!array.is_array() || array.empty() || array.size() % stride != 0)
        fail(at, "must be a non-empty array of " + std::to_string(stride) + " numbers per point");
    std::vector<double> numbers;
    for (std::size_t n = 0; n < array.size(); ++n) {
        if (!array[n].is_number()) fail(at, "entry " + std::to_string(n) + " must be a number");
        const double v = array[n].get<double>();
        if (!std::isfinite(v)) fail(at, "entry " + std::to_string(n) + " must be finite");
        numbers.push_back(v);
    }
    for (std::size_t point = 0; point < numbers.size() / stride; ++point) {
        const double x = numbers[point * stride];
        if (point > 0 && x < numbers[(point - 1) * stride])
            fail(at, "point " + std::to_string(point) + ": positions must be non-decreasing");
    }
    return numbers;
}

void check_unit(const std::vector<double>& numbers, std::size_t stride, std::size_t first, std::size_t last,
                const std::string& where) {
    for (std::size_t point = 0; point < numbers.size() / stride; ++point)
        for (std::size_t c = first; c <= last; ++c) {
            const double v = numbers[point * stride + c];
            if (v < 0.0 || v > 1.0)
                fail(where, "point " + std::to_string(point) + ": " + json(v).dump() + " is outside [0, 1]");
        }
}

// One piecewise-linear curve of `channels` values over x, from a flat array of (x, channels..., extras...).
// Preset files are small (tens of points): the vectors per point are not in any render loop.
struct Curve {
    std::vector<double> x;
    std::vector<std::vector<double>> values;  ///< per point

    // The value approached from the left (left == true) or right of x: at a repeated position the first point
    // holds on the left and the last on the right; beyond the ends the curve is constant.
    std::vector<double> limit(double at, bool left) const {
        if (at < x.front() || (at == x.front() && left)) return values.front();
        if (at > x.back() || (at == x.back() && !left)) return values.back();
        // First index with x >= at (left limit) or x > at (right limit).
        const auto it = left ? std::lower_bound(x.begin(), x.end(), at) : std::upper_bound(x.begin(), x.end(), at);
        const std::size_t upper = static_cast<std::size_t>(it - x.begin());
        if (left && x[upper] == at) return values[upper];
        if (!left && upper > 0 && x[upper - 1] == at) return values[upper - 1];
        const std::size_t lower = upper - 1;
        const double t = (at - x[lower]) / (x[upper] - x[lower]);
        std::vector<double> result(values[lower].size());
        for (std::size_t c = 0; c < result.size(); ++c)
            result[c] = values[lower][c] + t * (values[upper][c] - values[lower][c]);
        return result;
    }
};

Curve make_curve(const std::vector<double>& numbers, std::size_t stride, std::size_t channels) {
    Curve curve;
    for (std::size_t point = 0; point < numbers.size() / stride; ++point) {
        curve.x.push_back(numbers[point * stride]);
        curve.values.emplace_back(numbers.begin() + point * stride + 1,
                                  numbers.begin() + point * stride + 1 + channels);
    }
    return curve;
}

}  // namespace

std::vector<ParaviewPreset> parse_paraview_presets(const std::string& json_text, const std::string& label) {
    json document;
    try {
        document = json::parse(json_text);
    } catch (const json::exception& e) {
        fail(label, std::string("invalid JSON: ") + e.what());
    }
    // ParaView writes an array; a single preset object is accepted too (what one copies out of such a file).
    if (document.is_object()) document = json::array({document});
    if (!document.is_array() || document.empty()) fail(label, "must be a JSON array of presets");
    std::vector<ParaviewPreset> presets;
    for (std::size_t n = 0; n < document.size(); ++n) {
        const json& object = document[n];
        const std::string where = label + ": [" + std::to_string(n) + "]";
        if (!object.is_object()) fail(where, "must be an object");
        ParaviewPreset preset;
        if (!object.contains("Name") || !object["Name"].is_string()) fail(where + ".Name", "is required (a string)");
        preset.name = object["Name"].get<std::string>();
        if (object.contains("ColorSpace")) {
            if (!object["ColorSpace"].is_string()) fail(where + ".ColorSpace", "must be a string");
            const std::string space = object["ColorSpace"].get<std::string>();
            if (space != "RGB")
                fail(where + ".ColorSpace",
                     "'" + space + "' is not supported (volren interpolates in RGB: use \"RGB\")");
        }
        if (!object.contains("RGBPoints")) fail(where + ".RGBPoints", "is required");
        preset.rgb_points = read_points(object, "RGBPoints", 4, where);
        check_unit(preset.rgb_points, 4, 1, 3, where + ".RGBPoints");
        if (object.contains("Points")) {
            preset.opacity_points = read_points(object, "Points", 4, where);
            check_unit(preset.opacity_points, 4, 1, 1, where + ".Points");
            for (std::size_t point = 0; point < preset.opacity_points.size() / 4; ++point)
                if (preset.opacity_points[point * 4 + 2] != 0.5 || preset.opacity_points[point * 4 + 3] != 0.0)
                    fail(where + ".Points", "point " + std::to_string(point) +
                                                ": midpoint/sharpness other than 0.5/0 are not supported (volren's "
                                                "opacity is piecewise linear)");
        }
        presets.push_back(std::move(preset));
    }
    return presets;
}

std::vector<ParaviewPreset> read_paraview_presets(const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(path.string(), "cannot open preset file");
    std::stringstream text;
    text << file.rdbuf();
    return parse_paraview_presets(text.str(), path.string());
}

const ParaviewPreset& find_paraview_preset(const std::vector<ParaviewPreset>& presets, const std::string& name,
                                           const std::string& label) {
    if (name.empty()) {
        if (presets.size() != 1)
            fail(label, "holds " + std::to_string(presets.size()) + " presets: name the one to use");
        return presets.front();
    }
    for (const ParaviewPreset& preset : presets)
        if (preset.name == name) return preset;
    std::string names;
    for (const ParaviewPreset& preset : presets)
        names += (names.empty() ? "" : ", ") + preset.name;
    fail(label, "no preset named '" + name + "' (the file holds: " + names + ")");
}

TransferFunction1D to_transfer_function(const ParaviewPreset& preset, const std::string& label) {
    if (preset.opacity_points.empty())
        fail(label, "preset '" + preset.name + "' has no \"Points\" (opacity): volren needs an opacity curve");
    const Curve colour = make_curve(preset.rgb_points, 4, 3);
    const Curve opacity = make_curve(preset.opacity_points, 4, 1);
    std::vector<double> positions = colour.x;
    positions.insert(positions.end(), opacity.x.begin(), opacity.x.end());
    std::sort(positions.begin(), positions.end());
    positions.erase(std::unique(positions.begin(), positions.end()), positions.end());

    TransferFunction1D function;
    const auto point = [](double x, const std::vector<double>& rgb, const std::vector<double>& alpha) {
        return TransferFunctionPoint{x, glm::dvec3(rgb[0], rgb[1], rgb[2]), alpha[0]};
    };
    for (double x : positions) {
        // Each position gives one point, or two (left then right limit) where either curve jumps.
        const auto rgb_left = colour.limit(x, true), rgb_right = colour.limit(x, false);
        const auto alpha_left = opacity.limit(x, true), alpha_right = opacity.limit(x, false);
        function.points.push_back(point(x, rgb_left, alpha_left));
        if (rgb_left != rgb_right || alpha_left != alpha_right)
            function.points.push_back(point(x, rgb_right, alpha_right));
    }
    return function;
}

ParaviewPreset to_paraview_preset(const TransferFunction1D& function, const std::string& name) {
    ParaviewPreset preset;
    preset.name = name;
    for (const TransferFunctionPoint& p : function.points) {
        preset.rgb_points.insert(preset.rgb_points.end(), {p.value, p.rgb.r, p.rgb.g, p.rgb.b});
        preset.opacity_points.insert(preset.opacity_points.end(), {p.value, p.alpha, 0.5, 0.0});
    }
    return preset;
}

std::string paraview_presets_to_json(const std::vector<ParaviewPreset>& presets) {
    json document = json::array();
    for (const ParaviewPreset& preset : presets) {
        json object = {
            {"Name", preset.name}, {"ColorSpace", "RGB"}, {"Creator", "volren"}, {"RGBPoints", preset.rgb_points}};
        if (!preset.opacity_points.empty()) object["Points"] = preset.opacity_points;
        document.push_back(object);
    }
    return document.dump(2) + "\n";
}

void write_paraview_presets(const std::vector<ParaviewPreset>& presets, const std::filesystem::path& path) {
    std::ofstream file(path, std::ios::binary);
    if (file) file << paraview_presets_to_json(presets);
    if (!file) fail(path.string(), "cannot write preset file");
}

namespace scene_json {

TransferFunction1D read_paraview_preset_function(const Reader& reader, const nlohmann::json& object,
                                                 const std::filesystem::path& base) {
    reader.check_keys(object, {"type", "path", "name", "range", "opacity_unit_distance"});
    const std::string path = reader.string(object, "path", "");
    if (path.empty()) reader.fail("path", "is required (the preset file)");
    const std::filesystem::path file = base / path;
    const std::string name = reader.string(object, "name", "");
    TransferFunction1D function;
    try {
        const auto presets = read_paraview_presets(file);
        function = to_transfer_function(find_paraview_preset(presets, name, file.string()), file.string());
    } catch (const Error& e) {
        reader.fail("path", e.what());
    }
    if (object.contains("range")) {
        // Like ParaView's "rescale to data range": the preset's positions map linearly onto [low, high].
        const json& range = object["range"];
        if (!range.is_array() || range.size() != 2 || !range[0].is_number() || !range[1].is_number())
            reader.fail("range", "must be [low, high]");
        const double low = range[0].get<double>(), high = range[1].get<double>();
        if (!std::isfinite(low) || !std::isfinite(high) || !(low < high))
            reader.fail("range", "must be finite with low < high");
        const double first = function.points.front().value, last = function.points.back().value;
        if (!(last > first)) reader.fail("range", "the preset spans a single position: nothing to rescale");
        for (TransferFunctionPoint& p : function.points)
            p.value = low + (p.value - first) / (last - first) * (high - low);
    }
    function.opacity_unit_distance = reader.number(object, "opacity_unit_distance", 1.0, 0.0, 1e30, false);
    return function;
}

}  // namespace scene_json

}  // namespace volren
