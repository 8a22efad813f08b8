#include <volren/scene.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <volren/error.h>
#include <volren/volume_io.h>

#include "scene_json.h"

namespace volren {

std::string_view to_string(Classification classification) {
    switch (classification) {
    case Classification::post: return "post";
    }
    return "unknown";
}

std::string_view to_string(Filter filter) {
    switch (filter) {
    case Filter::nearest: return "nearest";
    case Filter::trilinear: return "trilinear";
    }
    return "unknown";
}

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
        reader.check_keys(object, {"path"});
        return VolumeFromFile{base / reader.string(object, "path", "")};
    }
    if (object.contains("raw")) {
        reader.check_keys(object, {"raw", "dims", "type", "spacing", "origin", "endian", "offset"});
        RawVolumeDescription raw;
        raw.path = base / reader.string(object, "raw", "");
        raw.dims = reader.dims(object, "dims", std::nullopt);
        raw.type = read_scalar_type(reader, object, "type");
        raw.spacing = reader.positive_vec3(object, "spacing", glm::dvec3(1.0));
        raw.origin = reader.vec3(object, "origin", glm::dvec3(0.0));
        const std::string endian = reader.string(object, "endian", "little");
        if (endian != "little" && endian != "big") reader.fail("endian", "must be \"little\" or \"big\"");
        raw.endian = endian == "big" ? Endian::big : Endian::little;
        raw.offset = static_cast<std::uint64_t>(reader.number(object, "offset", 0.0, 0.0, 1e18, true));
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

TransferFunction1D read_transfer_function(const Reader& reader, const json& object) {
    reader.require_object(object);
    reader.check_keys(object, {"type", "opacity_unit_distance", "points"});
    const std::string type = reader.string(object, "type", "1d");
    if (type != "1d") reader.fail("type", "unknown transfer function type '" + type + "' (supported: 1d)");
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
        point_reader.check_keys(point, {"value", "rgb", "alpha"});
        TransferFunctionPoint p;
        if (!point.contains("value")) point_reader.fail("value", "is required");
        p.value = point_reader.number(point, "value", 0.0, -1e38, 1e38);
        p.rgb = point_reader.unit_vec3(point, "rgb", glm::dvec3(1.0));
        p.alpha = point_reader.number(point, "alpha", 0.0, 0.0, 1.0);
        if (!function.points.empty() && p.value < function.points.back().value)
            point_reader.fail("value", "points must be sorted by value (a repeated value makes a step)");
        function.points.push_back(p);
    }
    return function;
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
            const double length = std::sqrt(direction.x * direction.x + direction.y * direction.y +
                                            direction.z * direction.z);
            if (!(length > 0.0) || !std::isfinite(length)) reader.fail("light", "direction must be non-zero");
            shading.headlight = false;
            shading.light_direction = direction / length;
        }
    }
    return shading;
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
    OrbitView view;
    view.azimuth = reader.number(object, "azimuth", view.azimuth, -1e6, 1e6);
    view.elevation = reader.number(object, "elevation", view.elevation, -90.0, 90.0);
    view.zoom = reader.number(object, "zoom", view.zoom, 0.0, 1e6, false);
    view.projection = read_projection(reader, object);
    view.fov_y = reader.number(object, "fov_y", view.fov_y, 0.0, 180.0, false, false);
    return view;
}

} // namespace

Scene parse_scene(std::string_view json_text, const std::filesystem::path& scene_path,
                  std::span<const std::string> overrides) {
    const std::string label = scene_path.empty() ? std::string("scene") : scene_path.string();
    json document;
    try {
        document = json::parse(json_text.begin(), json_text.end(), nullptr, true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
        throw Error(label + ": invalid JSON: " + e.what());
    }
    for (const std::string& assignment : overrides) scene_json::apply_override(document, assignment, label);

    const Reader reader(label, "");
    reader.require_object(document);
    reader.check_keys(document, {"description", "volume", "transfer_function", "classification", "shading",
                                 "gradient", "filter", "sampling", "camera", "image", "renderer"});
    const std::filesystem::path base = scene_path.empty() ? std::filesystem::path(".") : scene_path.parent_path();
    Scene scene;
    scene.source = scene_path;
    if (!document.contains("volume")) reader.fail("volume", "is required");
    scene.volume_source = read_volume(reader.child("volume"), document["volume"], base);
    if (!document.contains("transfer_function")) reader.fail("transfer_function", "is required");
    scene.transfer_function = read_transfer_function(reader.child("transfer_function"), document["transfer_function"]);
    const std::string classification = reader.string(document, "classification", "post");
    if (classification != "post")
        reader.fail("classification", "unknown classification '" + classification + "' (supported: post)");
    if (document.contains("shading")) scene.shading = read_shading(reader.child("shading"), document["shading"]);
    const std::string gradient = reader.string(document, "gradient", "central");
    const auto op = parse_gradient_operator(gradient);
    if (!op) reader.fail("gradient", "unknown gradient operator '" + gradient + "' (use central or sobel)");
    scene.gradient = *op;
    const std::string filter = reader.string(document, "filter", "trilinear");
    if (filter == "nearest") scene.filter = Filter::nearest;
    else if (filter == "trilinear") scene.filter = Filter::trilinear;
    else reader.fail("filter", "unknown filter '" + filter + "' (use nearest or trilinear)");
    if (document.contains("sampling")) {
        const Reader sampling = reader.child("sampling");
        const json& object = document["sampling"];
        sampling.require_object(object);
        sampling.check_keys(object, {"step", "early_termination"});
        scene.sampling.step = sampling.number(object, "step", scene.sampling.step, 0.0, 1e6, false);
        scene.sampling.early_termination =
            sampling.number(object, "early_termination", scene.sampling.early_termination, 0.0, 1.0, false);
    }
    if (document.contains("camera")) scene.camera = read_camera(reader.child("camera"), document["camera"]);
    if (document.contains("image")) {
        const Reader image = reader.child("image");
        const json& object = document["image"];
        image.require_object(object);
        image.check_keys(object, {"width", "height", "background"});
        scene.image.width = image.integer(object, "width", scene.image.width, 1, 16384);
        scene.image.height = image.integer(object, "height", scene.image.height, 1, 16384);
        scene.image.background = image.unit_vec3(object, "background", scene.image.background);
    }
    scene.renderer = reader.string(document, "renderer", "cpu");
    if (scene.renderer != "cpu") reader.fail("renderer", "unknown renderer '" + scene.renderer + "' (available: cpu)");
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
        scene.volume = std::make_shared<const Volume>(load_scene_volume(scene.volume_source, load_options));
    } catch (const Error& e) {
        // The loader names the volume file; say which scene asked for it too.
        throw Error(scene_path.string() + ": volume: " + e.what());
    }
    return scene;
}

Volume load_scene_volume(const VolumeSource& source, const LoadOptions& load_options) {
    if (const auto* file = std::get_if<VolumeFromFile>(&source)) return load_volume(file->path, load_options);
    if (const auto* raw = std::get_if<RawVolumeDescription>(&source)) return load_raw(*raw, load_options);
    const auto& generated = std::get<VolumeFromGenerator>(source);
    const glm::ivec3 dims = generated.options.dims;
    if (dims != glm::ivec3(0)) {
        const auto bytes = volume_size_bytes(dims, generated.options.type);
        if (!bytes || *bytes > load_options.max_memory_bytes)
            throw Error("volume.generate: " + generated.name + " of the requested dims exceeds the memory budget");
    }
    return generate(generated.name, generated.options);
}

Camera resolve_camera(const Scene& scene) {
    if (const auto* camera = std::get_if<Camera>(&scene.camera)) return *camera;
    if (!scene.volume) throw Error("resolve_camera: the scene's volume is not loaded");
    return orbit_camera(std::get<OrbitView>(scene.camera), scene.volume->bounds_min(), scene.volume->bounds_max());
}

} // namespace volren
