#include <volren/core/scene_file.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <volren/core/error.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/core/volume_io.h>

#include "scene_json.h"
#include "scene_paraview_preset.h"

namespace volren {

namespace {

using nlohmann::json;
using scene_json::Reader;

ScalarType read_scalar_type(const Reader& reader, const json& object, std::string_view key) {
    const std::string name = reader.string(object, key, "uint8");
    const auto type = parse_scalar_type(name);
    if (!type) reader.fail(key, "unknown scalar type '" + name + "' (use uint8, uint16, int16 or float32)");
    return *type;
}

VolumeSource read_volume(const Reader& reader, const json& object, const std::filesystem::path& base) {
    reader.require_object(object);
    const int sources = int(object.contains("path")) + int(object.contains("raw")) + int(object.contains("generate"));
    if (sources != 1) reader.fail("", "needs exactly one of 'path', 'raw' or 'generate'");
    if (object.contains("path")) {
        reader.check_keys(object, {"path", "time", "series"});
        const std::string path = reader.string(object, "path", "");
        if (path.empty()) reader.fail("path", "must not be empty");
        // The frame count is known only once the file is read: the loader checks the upper bound.
        const int time_frame = object.contains("time") ? reader.integer(object, "time", 0, 0, INT_MAX) : -1;
        VolumeFromFile file{base / path, time_frame, reader.string(object, "series", "")};
        if (object.contains("series") && file.series.empty()) reader.fail("series", "must not be empty");
        return file;
    }
    if (object.contains("raw")) {
        reader.check_keys(object, {"raw", "dims", "type", "spacing", "origin", "endian", "offset"});
        RawVolumeDescription raw;
        const std::string path = reader.string(object, "raw", "");
        if (path.empty()) reader.fail("raw", "must not be empty");
        raw.path = base / path;
        raw.dims = reader.dims(object, "dims", std::nullopt);
        raw.type = read_scalar_type(reader, object, "type");
        raw.spacing = reader.positive_vec3(object, "spacing", glm::dvec3(1.0));
        raw.origin = reader.vec3(object, "origin", glm::dvec3(0.0));
        const std::string endian = reader.string(object, "endian", "little");
        if (endian != "little" && endian != "big") reader.fail("endian", "must be \"little\" or \"big\"");
        raw.endian = endian == "big" ? Endian::big : Endian::little;
        const double offset = reader.number(object, "offset", 0.0, 0.0, 1e18, true);
        if (offset != std::floor(offset)) reader.fail("offset", "must be a whole number of bytes");
        raw.offset = static_cast<std::uint64_t>(offset);
        return raw;
    }
    reader.check_keys(object, {"generate", "dims", "type", "spacing", "origin", "value", "axis"});
    VolumeFromGenerator generated;
    generated.name = reader.string(object, "generate", "");
    const auto known = generator_names();
    if (std::find(known.begin(), known.end(), generated.name) == known.end())
        reader.fail("generate", "unknown generator '" + generated.name + "'");
    if (object.contains("dims")) generated.options.dims = reader.dims(object, "dims", std::nullopt);
    generated.options.type = read_scalar_type(reader, object, "type");
    generated.options.spacing = reader.positive_vec3(object, "spacing", glm::dvec3(1.0));
    generated.options.origin = reader.vec3(object, "origin", glm::dvec3(0.0));
    generated.options.value = reader.number(object, "value", 100.0, -1e38, 1e38);
    generated.options.axis = reader.integer(object, "axis", 0, 0, 2);
    return generated;
}

TransferFunction1D read_transfer_function_1d(const Reader& reader, const json& object) {
    reader.check_keys(object, {"type", "opacity_unit_distance", "points"});
    TransferFunction1D function;
    function.opacity_unit_distance = reader.number(object, "opacity_unit_distance", 1.0, 0.0, 1e30, false);
    if (!object.contains("points")) reader.fail("points", "is required");
    const json& points = object["points"];
    const Reader points_reader = reader.child("points");
    if (!points.is_array() || points.empty()) points_reader.fail("", "must be a non-empty array");
    for (std::size_t n = 0; n < points.size(); ++n) {
        const Reader point_reader = points_reader.child(std::to_string(n));
        const json& point = points[n];
        point_reader.require_object(point);
        point_reader.check_keys(point, {"value", "rgb", "alpha", "step"});
        TransferFunctionPoint p;
        if (!point.contains("value")) point_reader.fail("value", "is required");
        p.value = point_reader.number(point, "value", 0.0, -1e38, 1e38);
        p.rgb = point_reader.unit_vec3(point, "rgb", glm::dvec3(1.0));
        p.alpha = point_reader.number(point, "alpha", 0.0, 0.0, 1.0);
        if (!function.points.empty() && p.value < function.points.back().value)
            point_reader.fail("value", "points must be sorted by value (a repeated value makes a step)");
        if (point.contains("step")) {
            if (!point["step"].is_boolean()) point_reader.fail("step", "must be true or false");
            // A hard step: the previous point's colour and opacity hold up to this value, then jump to this one's.
            if (point["step"].get<bool>() && !function.points.empty()) {
                TransferFunctionPoint held = function.points.back();
                held.value = p.value;
                function.points.push_back(held);
            }
        }
        function.points.push_back(p);
    }
    return function;
}

// The opacity_unit_distance of every transfer function type lives beside its type-specific fields.
double read_opacity_unit_distance(const Reader& reader, const json& object) {
    return reader.number(object, "opacity_unit_distance", 1.0, 0.0, 1e30, false);
}

const json& required_array(const Reader& reader, const json& object, std::string_view key) {
    if (!object.contains(key)) reader.fail(key, "is required");
    const json& array = object[std::string(key)];
    if (!array.is_array() || array.empty()) reader.fail(key, "must be a non-empty array");
    return array;
}

glm::dvec2 read_interval(const Reader& reader, const json& object, std::string_view key) {
    const auto it = object.find(key);
    if (it == object.end()) reader.fail(key, "is required");
    if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
        reader.fail(key, "must be [low, high]");
    const glm::dvec2 interval((*it)[0].get<double>(), (*it)[1].get<double>());
    if (!std::isfinite(interval.x) || !std::isfinite(interval.y) || interval.x > interval.y)
        reader.fail(key, "must be finite with low <= high");
    return interval;
}

TransferFunction2D read_isovalue_contours(const Reader& reader, const json& object) {
    reader.check_keys(object, {"type", "opacity_unit_distance", "surfaces"});
    IsovalueContours contours;
    const json& surfaces = required_array(reader, object, "surfaces");
    for (std::size_t n = 0; n < surfaces.size(); ++n) {
        const Reader item = reader.child("surfaces").child(std::to_string(n));
        item.require_object(surfaces[n]);
        item.check_keys(surfaces[n], {"value", "rgb", "alpha", "width"});
        if (!surfaces[n].contains("value")) item.fail("value", "is required");
        IsovalueSurface surface;
        surface.value = item.number(surfaces[n], "value", 0.0, -1e38, 1e38);
        surface.rgb = item.unit_vec3(surfaces[n], "rgb", glm::dvec3(1.0));
        surface.alpha = item.number(surfaces[n], "alpha", 1.0, 0.0, 1.0);
        surface.width = item.number(surfaces[n], "width", 1.0, 0.0, 1e30, false);
        contours.surfaces.push_back(surface);
    }
    return contours;
}

TransferFunction2D read_region_boundaries(const Reader& reader, const json& object) {
    reader.check_keys(object, {"type", "opacity_unit_distance", "materials"});
    RegionBoundaries boundaries;
    const json& materials = required_array(reader, object, "materials");
    if (materials.size() < 2) reader.fail("materials", "needs at least two materials");
    for (std::size_t n = 0; n < materials.size(); ++n) {
        const Reader item = reader.child("materials").child(std::to_string(n));
        item.require_object(materials[n]);
        item.check_keys(materials[n], {"value", "rgb", "alpha"});
        if (!materials[n].contains("value")) item.fail("value", "is required");
        RegionMaterial material;
        material.value = item.number(materials[n], "value", 0.0, -1e38, 1e38);
        material.rgb = item.unit_vec3(materials[n], "rgb", glm::dvec3(1.0));
        material.alpha = item.number(materials[n], "alpha", 1.0, 0.0, 1.0);
        if (!boundaries.materials.empty() && !(material.value > boundaries.materials.back().value))
            item.fail("value", "materials must be sorted by strictly increasing value");
        boundaries.materials.push_back(material);
    }
    return boundaries;
}

TransferFunction2D read_widgets(const Reader& reader, const json& object) {
    reader.check_keys(object, {"type", "opacity_unit_distance", "widgets"});
    Widgets2D widgets;
    const json& items = required_array(reader, object, "widgets");
    for (std::size_t n = 0; n < items.size(); ++n) {
        const Reader item = reader.child("widgets").child(std::to_string(n));
        item.require_object(items[n]);
        item.check_keys(items[n], {"shape", "value", "gradient_magnitude", "rgb", "alpha"});
        Widget2D widget;
        const std::string shape = item.string(items[n], "shape", "rectangle");
        if (shape == "rectangle") widget.shape = Widget2D::Shape::rectangle;
        else if (shape == "triangle") widget.shape = Widget2D::Shape::triangle;
        else item.fail("shape", "must be \"rectangle\" or \"triangle\"");
        widget.value_range = read_interval(item, items[n], "value");
        widget.gradient_range = read_interval(item, items[n], "gradient_magnitude");
        if (widget.gradient_range.x < 0.0) item.fail("gradient_magnitude", "must not be negative");
        widget.rgb = item.unit_vec3(items[n], "rgb", glm::dvec3(1.0));
        widget.alpha = item.number(items[n], "alpha", 1.0, 0.0, 1.0);
        widgets.widgets.push_back(widget);
    }
    return widgets;
}

void read_transfer_function(const Reader& reader, const json& object, Scene& scene, const std::filesystem::path& base) {
    reader.require_object(object);
    const std::string type = reader.string(object, "type", "1d");
    if (type == "1d") {
        scene.transfer_function = read_transfer_function_1d(reader, object);
        return;
    }
    if (type == "paraview_preset") {
        scene.transfer_function = scene_json::read_paraview_preset_function(reader, object, base);
        return;
    }
    if (type == "isovalue_contours") scene.transfer_function_2d = read_isovalue_contours(reader, object);
    else if (type == "region_boundaries") scene.transfer_function_2d = read_region_boundaries(reader, object);
    else if (type == "2d") scene.transfer_function_2d = read_widgets(reader, object);
    else
        reader.fail("type", "unknown transfer function type '" + type +
                                "' (use 1d, paraview_preset, isovalue_contours, region_boundaries or 2d)");
    scene.transfer_function.opacity_unit_distance = read_opacity_unit_distance(reader, object);
}

std::optional<PhongShading> read_shading(const Reader& reader, const json& value) {
    if (value.is_string()) {
        if (value.get<std::string>() != "none") reader.fail("", "must be \"none\" or an object with \"model\"");
        return std::nullopt;
    }
    reader.require_object(value);
    reader.check_keys(value, {"model", "ambient", "diffuse", "specular", "shininess", "light"});
    const std::string model = reader.string(value, "model", "phong");
    if (model != "phong") reader.fail("model", "unknown shading model '" + model + "' (supported: phong)");
    PhongShading shading;
    shading.ambient = reader.number(value, "ambient", shading.ambient, 0.0, 1.0);
    shading.diffuse = reader.number(value, "diffuse", shading.diffuse, 0.0, 1.0);
    shading.specular = reader.number(value, "specular", shading.specular, 0.0, 1.0);
    shading.shininess = reader.number(value, "shininess", shading.shininess, 0.0, 10000.0);
    if (value.contains("light")) {
        const json& light = value["light"];
        if (light.is_string()) {
            if (light.get<std::string>() != "headlight") reader.fail("light", "must be \"headlight\" or [dx,dy,dz]");
        } else {
            const glm::dvec3 direction = reader.vec3(value, "light", glm::dvec3(0.0));
            const double length =
                std::sqrt(direction.x * direction.x + direction.y * direction.y + direction.z * direction.z);
            if (!(length > 0.0) || !std::isfinite(length)) reader.fail("light", "direction must be non-zero");
            shading.headlight = false;
            shading.light_direction = direction / length;
        }
    }
    return shading;
}

std::optional<Shadows> read_shadows(const Reader& reader, const json& value) {
    if (value.is_boolean()) return value.get<bool>() ? std::optional<Shadows>(Shadows{}) : std::nullopt;
    if (!value.is_object()) reader.fail("", "must be true, false or an object with \"quality\"");
    reader.check_keys(value, {"quality"});
    Shadows shadows;
    const std::string quality = reader.string(value, "quality", "high");
    bool known = false;
    for (auto q : {Shadows::Quality::high, Shadows::Quality::medium, Shadows::Quality::low})
        if (quality == to_string(q)) {
            shadows.quality = q;
            known = true;
        }
    if (!known) reader.fail("quality", "unknown quality '" + quality + "' (use high, medium or low)");
    return shadows;
}

Projection read_projection(const Reader& reader, const json& object) {
    const std::string name = reader.string(object, "projection", "orthographic");
    if (name == "orthographic") return Projection::orthographic;
    if (name == "perspective") return Projection::perspective;
    reader.fail("projection", "must be \"orthographic\" or \"perspective\"");
}

CameraSetting read_camera(const Reader& reader, const json& object) {
    reader.require_object(object);
    if (object.contains("position")) {
        reader.check_keys(object, {"projection", "position", "look_at", "up", "height", "fov_y"});
        Camera camera;
        camera.projection = read_projection(reader, object);
        camera.position = reader.vec3(object, "position", glm::dvec3(0.0));
        if (!object.contains("look_at")) reader.fail("look_at", "is required with 'position'");
        camera.look_at = reader.vec3(object, "look_at", glm::dvec3(0.0));
        camera.up = reader.vec3(object, "up", glm::dvec3(0.0, 0.0, 1.0));
        if (camera.projection == Projection::orthographic) {
            if (!object.contains("height")) reader.fail("height", "is required for an orthographic camera");
            camera.height = reader.number(object, "height", 1.0, 0.0, 1e30, false);
            if (object.contains("fov_y")) reader.fail("fov_y", "applies to perspective cameras only");
        } else {
            camera.fov_y = reader.number(object, "fov_y", 30.0, 0.0, 180.0, false, false);
            if (object.contains("height")) reader.fail("height", "applies to orthographic cameras only");
        }
        if (camera.position == camera.look_at) reader.fail("look_at", "must differ from 'position'");
        return camera;
    }
    reader.check_keys(object, {"azimuth", "elevation", "zoom", "projection", "fov_y"});
    if (reader.string(object, "projection", "orthographic") == "orthographic" && object.contains("fov_y"))
        reader.fail("fov_y", "applies to perspective cameras only");
    OrbitView view;
    view.azimuth = reader.number(object, "azimuth", view.azimuth, -1e6, 1e6);
    view.elevation = reader.number(object, "elevation", view.elevation, -90.0, 90.0);
    view.zoom = reader.number(object, "zoom", view.zoom, 0.0, 1e6, false);
    view.projection = read_projection(reader, object);
    view.fov_y = reader.number(object, "fov_y", view.fov_y, 0.0, 180.0, false, false);
    return view;
}

// "sampling": the step or the error budget (not both), early termination, skipping, jitter.
void read_sampling(const Reader& sampling, const json& object, Scene& scene) {
    sampling.require_object(object);
    sampling.check_keys(object, {"step", "early_termination", "empty_space_skipping", "jitter", "max_error"});
    scene.sampling.step = sampling.number(object, "step", scene.sampling.step, 0.0, 1e6, false);
    if (object.contains("max_error")) {
        if (object.contains("step"))
            sampling.fail("max_error", "give either 'step' or 'max_error', not both (max_error chooses the step)");
        scene.sampling_max_error = sampling.number(object, "max_error", 0.0, 0.0, 1.0, false);
    }
    scene.sampling.early_termination =
        sampling.number(object, "early_termination", scene.sampling.early_termination, 0.0, 1.0, false);
    scene.sampling.empty_space_skipping =
        sampling.boolean(object, "empty_space_skipping", scene.sampling.empty_space_skipping);
    scene.sampling.jitter = sampling.boolean(object, "jitter", scene.sampling.jitter);
}

Preintegration read_preintegration(const Reader& preintegration, const json& object) {
    preintegration.require_object(object);
    preintegration.check_keys(object, {"resolution"});
    Preintegration settings;
    settings.resolution = static_cast<std::size_t>(preintegration.integer(object, "resolution", 256, 2, 4096));
    return settings;
}

CropBox read_crop(const Reader& crop, const json& object) {
    crop.require_object(object);
    crop.check_keys(object, {"min", "max"});
    if (!object.contains("min")) crop.fail("min", "is required");
    if (!object.contains("max")) crop.fail("max", "is required");
    CropBox box{crop.vec3(object, "min", glm::dvec3(0.0)), crop.vec3(object, "max", glm::dvec3(0.0))};
    for (int axis = 0; axis < 3; ++axis)
        if (!(box.min[axis] < box.max[axis])) crop.fail("max", "must exceed 'min' on every axis");
    return box;
}

std::vector<ClipPlane> read_clip_planes(const Reader& reader, const json& array) {
    if (!array.is_array()) reader.fail("", "must be an array of {\"point\": [x, y, z], \"normal\": [nx, ny, nz]}");
    if (array.size() > static_cast<std::size_t>(max_clip_planes))
        reader.fail(
            "", "at most " + std::to_string(max_clip_planes) + " planes (" + std::to_string(array.size()) + " given)");
    std::vector<ClipPlane> planes;
    for (std::size_t n = 0; n < array.size(); ++n) {
        const Reader item = reader.child(std::to_string(n));
        item.require_object(array[n]);
        item.check_keys(array[n], {"point", "normal"});
        if (!array[n].contains("point")) item.fail("point", "is required");
        if (!array[n].contains("normal")) item.fail("normal", "is required");
        ClipPlane plane{item.vec3(array[n], "point", glm::dvec3(0.0)), item.vec3(array[n], "normal", glm::dvec3(0.0))};
        const double length = std::sqrt(plane.normal.x * plane.normal.x + plane.normal.y * plane.normal.y +
                                        plane.normal.z * plane.normal.z);
        if (!(length > 0.0) || !std::isfinite(length)) item.fail("normal", "must be non-zero");
        plane.normal /= length;
        planes.push_back(plane);
    }
    return planes;
}

GradientOpacity read_gradient_opacity(const Reader& reader, const json& object) {
    reader.require_object(object);
    reader.check_keys(object, {"points"});
    const json& points = required_array(reader, object, "points");
    const Reader points_reader = reader.child("points");
    GradientOpacity function;
    for (std::size_t n = 0; n < points.size(); ++n) {
        const Reader point_reader = points_reader.child(std::to_string(n));
        const json& point = points[n];
        point_reader.require_object(point);
        point_reader.check_keys(point, {"value", "alpha"});
        if (!point.contains("value"))
            point_reader.fail("value", "is required (a gradient magnitude, value per world unit)");
        GradientOpacityPoint p;
        p.gradient_magnitude = point_reader.number(point, "value", 0.0, 0.0, 1e38);
        if (!point.contains("alpha")) point_reader.fail("alpha", "is required");
        p.alpha = point_reader.number(point, "alpha", 1.0, 0.0, 1.0);
        if (!function.points.empty() && p.gradient_magnitude < function.points.back().gradient_magnitude)
            point_reader.fail("value", "points must be sorted by gradient magnitude");
        function.points.push_back(p);
    }
    return function;
}

ImageSettings read_image(const Reader& image, const json& object) {
    image.require_object(object);
    image.check_keys(object, {"width", "height", "background"});
    ImageSettings settings;
    settings.width = image.integer(object, "width", settings.width, 1, 16384);
    settings.height = image.integer(object, "height", settings.height, 1, 16384);
    settings.background = image.unit_vec3(object, "background", settings.background);
    return settings;
}

GlOptions read_gl_options(const Reader& gl, const json& object) {
    gl.require_object(object);
    gl.check_keys(object, {"framebuffer", "interpolate_slices"});
    GlOptions options;
    const std::string framebuffer = gl.string(object, "framebuffer", "rgba32f");
    bool known = false;
    for (auto format :
         {GlOptions::Framebuffer::rgba8, GlOptions::Framebuffer::rgba16f, GlOptions::Framebuffer::rgba32f})
        if (framebuffer == to_string(format)) {
            options.framebuffer = format;
            known = true;
        }
    if (!known) gl.fail("framebuffer", "unknown framebuffer '" + framebuffer + "' (use rgba8, rgba16f or rgba32f)");
    options.interpolate_slices = gl.boolean(object, "interpolate_slices", false);
    return options;
}

}  // namespace

Scene parse_scene(std::string_view json_text, const std::filesystem::path& scene_path,
                  std::span<const std::string> overrides) {
    const std::string label = scene_path.empty() ? std::string("scene") : scene_path.string();
    json document;
    try {
        document = json::parse(json_text.begin(), json_text.end(), nullptr, true, /*ignore_comments=*/true);
    } catch (const json::exception& e) {
        // Parse errors and numbers too large for a double alike.
        throw Error(label + ": invalid JSON: " + e.what());
    }
    for (const std::string& assignment : overrides)
        scene_json::apply_override(document, assignment, label);

    const Reader reader(label, "");
    reader.require_object(document);
    if (document.contains("description") && !document["description"].is_string())
        reader.fail("description", "must be a string");
    reader.check_keys(document, {"description",
                                 "volume",
                                 "transfer_function",
                                 "classification",
                                 "shading",
                                 "gradient",
                                 "filter",
                                 "sampling",
                                 "preintegration",
                                 "gl",
                                 "camera",
                                 "image",
                                 "renderer",
                                 "optics",
                                 "shadows",
                                 "crop",
                                 "clip_planes",
                                 "isosurface",
                                 "average_intensity",
                                 "gradient_opacity"});
    const std::filesystem::path base = scene_path.empty() ? std::filesystem::path(".") : scene_path.parent_path();
    Scene scene;
    scene.source = scene_path;
    if (!document.contains("volume")) reader.fail("volume", "is required");
    scene.volume_source = read_volume(reader.child("volume"), document["volume"], base);
    if (!document.contains("transfer_function")) reader.fail("transfer_function", "is required");
    read_transfer_function(reader.child("transfer_function"), document["transfer_function"], scene, base);
    const std::string classification = reader.string(document, "classification", "post");
    const auto parsed_classification = parse_classification(classification);
    if (!parsed_classification)
        reader.fail("classification",
                    "unknown classification '" + classification + "' (use pre, pre_grey, post or preintegrated)");
    scene.classification = *parsed_classification;
    if (document.contains("shading")) scene.shading = read_shading(reader.child("shading"), document["shading"]);
    const std::string optics = reader.string(document, "optics", "emission_absorption");
    const auto parsed_optics = parse_optics(optics);
    if (!parsed_optics)
        reader.fail("optics", "unknown optical model '" + optics +
                                  "' (use emission_absorption, absorption, emission, maximum_intensity, "
                                  "minimum_intensity, average_intensity, additive or isosurface)");
    scene.optics = *parsed_optics;
    // The blend modes' own settings, each only with its mode.
    if (document.contains("isosurface")) {
        const Reader iso = reader.child("isosurface");
        if (scene.optics != Optics::isosurface) iso.fail("", "applies to optics isosurface only");
        iso.require_object(document["isosurface"]);
        iso.check_keys(document["isosurface"], {"values"});
        const json& values = required_array(iso, document["isosurface"], "values");
        for (std::size_t n = 0; n < values.size(); ++n) {
            if (!values[n].is_number() || !std::isfinite(values[n].get<double>()))
                iso.child("values").fail(std::to_string(n), "must be a finite number");
            scene.isosurfaces.values.push_back(values[n].get<double>());
        }
        if (scene.isosurfaces.values.size() > 16) iso.fail("values", "at most 16 values");
    } else if (scene.optics == Optics::isosurface) {
        reader.fail("isosurface", "is required with optics isosurface ({\"values\": [v1, v2, ...]})");
    }
    if (document.contains("average_intensity")) {
        const Reader average = reader.child("average_intensity");
        if (scene.optics != Optics::average_intensity) average.fail("", "applies to optics average_intensity only");
        average.require_object(document["average_intensity"]);
        average.check_keys(document["average_intensity"], {"range"});
        const glm::dvec2 range = read_interval(average, document["average_intensity"], "range");
        scene.average_range = AverageIntensityRange{range.x, range.y};
    }
    if (document.contains("gradient_opacity"))
        scene.gradient_opacity = read_gradient_opacity(reader.child("gradient_opacity"), document["gradient_opacity"]);
    if (document.contains("shadows")) scene.shadows = read_shadows(reader.child("shadows"), document["shadows"]);
    const std::string gradient = reader.string(document, "gradient", "central");
    const auto op = parse_gradient_operator(gradient);
    if (!op)
        reader.fail("gradient", "unknown gradient operator '" + gradient + "' (use central, sobel or zucker_hummel)");
    scene.gradient = *op;
    const std::string filter = reader.string(document, "filter", "trilinear");
    const auto parsed_filter = parse_filter(filter);
    if (!parsed_filter)
        reader.fail("filter",
                    "unknown filter '" + filter + "' (use nearest, trilinear, tricubic_bspline or catmull_rom)");
    scene.filter = *parsed_filter;
    if (document.contains("sampling")) read_sampling(reader.child("sampling"), document["sampling"], scene);
    if (document.contains("preintegration"))
        scene.preintegration = read_preintegration(reader.child("preintegration"), document["preintegration"]);
    if (document.contains("camera")) scene.camera = read_camera(reader.child("camera"), document["camera"]);
    if (document.contains("crop")) scene.cut.crop = read_crop(reader.child("crop"), document["crop"]);
    if (document.contains("clip_planes"))
        scene.cut.clip_planes = read_clip_planes(reader.child("clip_planes"), document["clip_planes"]);
    if (document.contains("image")) scene.image = read_image(reader.child("image"), document["image"]);
    if (document.contains("gl")) scene.gl = read_gl_options(reader.child("gl"), document["gl"]);
    const std::string renderer = reader.string(document, "renderer", "cpu");
    const auto kind = parse_renderer_kind(renderer);
    if (!kind) reader.fail("renderer", "unknown renderer '" + renderer + "' (use cpu, gl2d, gl3d or glray)");
    scene.renderer = *kind;
    // Combinations no renderer can render, and those this scene's renderer cannot, in one list for the parser, the
    // CLI, `volren plan` and the viewer (renderer_capabilities.h): errors, never ignored.
    if (const auto unsupported = unsupported_setting(scene, scene.renderer))
        reader.fail(unsupported->key, unsupported->reason);
    return scene;
}

Scene load_scene(const std::filesystem::path& scene_path, std::span<const std::string> overrides,
                 const LoadOptions& load_options) {
    std::ifstream file(scene_path, std::ios::binary);
    if (!file) throw Error(scene_path.string() + ": cannot open scene file");
    std::stringstream text;
    text << file.rdbuf();
    Scene scene = parse_scene(text.str(), scene_path, overrides);
    try {
        load_scene_volume_into(scene, load_options);
    } catch (const Error& e) {
        // The loader names the volume file; say which scene asked for it too.
        throw Error(scene_path.string() + ": volume: " + e.what());
    }
    return scene;
}

}  // namespace volren
