#include <volren/core/scene_writer.h>
#include <volren/core/scene_file.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include <volren/core/error.h>

namespace volren {

namespace {

using json = nlohmann::ordered_json;  // keys in the order written: the file reads like the docs

// One function per scene section, mirroring parse_scene (src/core/scene.cpp); each key is one line, so a key added
// to the parser is added here as one line beside its neighbours.

json vec3(const glm::dvec3& v) {
    return json::array({v.x, v.y, v.z});
}
json ivec3(const glm::ivec3& v) {
    return json::array({v.x, v.y, v.z});
}

std::string relative_path(const std::filesystem::path& path, const std::filesystem::path& destination) {
    const std::filesystem::path absolute = std::filesystem::absolute(path).lexically_normal();
    const std::filesystem::path directory = std::filesystem::absolute(destination).parent_path().lexically_normal();
    const std::filesystem::path relative = absolute.lexically_relative(directory);
    return (relative.empty() ? absolute : relative).generic_string();
}

json write_volume(const VolumeSource& source, const std::filesystem::path& destination) {
    if (const auto* file = std::get_if<VolumeFromFile>(&source)) {
        json object = {{"path", relative_path(file->path, destination)}};
        if (file->time_frame >= 0) object["time"] = file->time_frame;  // -1: not given
        if (!file->series.empty()) object["series"] = file->series;
        return object;
    }
    if (const auto* raw = std::get_if<RawVolumeDescription>(&source))
        return {{"raw", relative_path(raw->path, destination)},
                {"dims", ivec3(raw->dims)},
                {"type", std::string(to_string(raw->type))},
                {"spacing", vec3(raw->spacing)},
                {"origin", vec3(raw->origin)},
                {"endian", raw->endian == Endian::big ? "big" : "little"},
                {"offset", raw->offset}};
    const auto& generated = std::get<VolumeFromGenerator>(source);
    json object = {{"generate", generated.name},
                   {"type", std::string(to_string(generated.options.type))},
                   {"spacing", vec3(generated.options.spacing)},
                   {"origin", vec3(generated.options.origin)},
                   {"value", generated.options.value},
                   {"axis", generated.options.axis}};
    if (generated.options.dims != glm::ivec3(0)) object["dims"] = ivec3(generated.options.dims);  // 0: its default
    return object;
}

json write_transfer_function_2d(const TransferFunction2D& function) {
    if (const auto* contours = std::get_if<IsovalueContours>(&function)) {
        json surfaces = json::array();
        for (const IsovalueSurface& s : contours->surfaces)
            surfaces.push_back({{"value", s.value}, {"rgb", vec3(s.rgb)}, {"alpha", s.alpha}, {"width", s.width}});
        return {{"type", "isovalue_contours"}, {"surfaces", surfaces}};
    }
    if (const auto* regions = std::get_if<RegionBoundaries>(&function)) {
        json materials = json::array();
        for (const RegionMaterial& m : regions->materials)
            materials.push_back({{"value", m.value}, {"rgb", vec3(m.rgb)}, {"alpha", m.alpha}});
        return {{"type", "region_boundaries"}, {"materials", materials}};
    }
    json widgets = json::array();
    for (const Widget2D& w : std::get<Widgets2D>(function).widgets)
        widgets.push_back({{"shape", w.shape == Widget2D::Shape::triangle ? "triangle" : "rectangle"},
                           {"value", json::array({w.value_range.x, w.value_range.y})},
                           {"gradient_magnitude", json::array({w.gradient_range.x, w.gradient_range.y})},
                           {"rgb", vec3(w.rgb)},
                           {"alpha", w.alpha}});
    return {{"type", "2d"}, {"widgets", widgets}};
}

json write_transfer_function(const Scene& scene) {
    json object;
    if (scene.transfer_function_2d) {
        object = write_transfer_function_2d(*scene.transfer_function_2d);
    } else {
        json points = json::array();
        for (const TransferFunctionPoint& p : scene.transfer_function.points)
            points.push_back({{"value", p.value}, {"rgb", vec3(p.rgb)}, {"alpha", p.alpha}});
        object = {{"type", "1d"}, {"points", points}};
    }
    object["opacity_unit_distance"] = scene.transfer_function.opacity_unit_distance;
    return object;
}

json write_shading(const std::optional<PhongShading>& shading) {
    if (!shading) return "none";
    return {{"model", "phong"},
            {"ambient", shading->ambient},
            {"diffuse", shading->diffuse},
            {"specular", shading->specular},
            {"shininess", shading->shininess},
            {"light", shading->headlight ? json("headlight") : vec3(shading->light_direction)}};
}

std::string projection_name(Projection projection) {
    return projection == Projection::perspective ? "perspective" : "orthographic";
}

json write_camera(const CameraSetting& setting) {
    if (const auto* camera = std::get_if<Camera>(&setting)) {
        json object = {{"projection", projection_name(camera->projection)},
                       {"position", vec3(camera->position)},
                       {"look_at", vec3(camera->look_at)},
                       {"up", vec3(camera->up)}};
        if (camera->projection == Projection::orthographic) object["height"] = camera->height;
        else object["fov_y"] = camera->fov_y;
        return object;
    }
    const auto& view = std::get<OrbitView>(setting);
    json object = {{"azimuth", view.azimuth},
                   {"elevation", view.elevation},
                   {"zoom", view.zoom},
                   {"projection", projection_name(view.projection)}};
    if (view.projection == Projection::perspective) object["fov_y"] = view.fov_y;
    return object;
}

// One line, with a space after each ':' and ',' (nlohmann's compact dump has none).
void compact(const json& value, std::string& out) {
    if (!value.is_object() && !value.is_array()) {
        out += value.dump();  // numbers at round-trip precision
        return;
    }
    out += value.is_object() ? '{' : '[';
    bool first = true;
    for (const auto& item : value.items()) {
        if (!first) out += ", ";
        first = false;
        if (value.is_object()) out += json(item.key()).dump() + ": ";
        compact(item.value(), out);
    }
    out += value.is_object() ? '}' : ']';
}

// Readable layout: one line per top-level key, and one per point, surface, material or widget; the rest compact.
void format(const json& value, int indent, std::string& out) {
    const auto holds_objects = [](const json& v) { return v.is_array() && !v.empty() && v.front().is_object(); };
    bool nested = holds_objects(value) || (indent == 0 && value.is_object());
    if (value.is_object())
        for (const auto& item : value.items())
            nested = nested || holds_objects(item.value());
    if (!nested) return compact(value, out);
    const std::string pad(indent + 2, ' ');
    const bool object = value.is_object();
    out += object ? "{\n" : "[\n";
    bool first = true;
    for (const auto& item : value.items()) {
        if (!first) out += ",\n";
        out += pad;
        first = false;
        if (object) out += json(item.key()).dump() + ": ";
        format(item.value(), indent + 2, out);
    }
    out += '\n';
    out.append(indent, ' ');
    out += object ? '}' : ']';
}

}  // namespace

std::string scene_to_json(const Scene& scene, const std::filesystem::path& destination) {
    json document;
    document["volume"] = write_volume(scene.volume_source, destination);
    document["transfer_function"] = write_transfer_function(scene);
    document["classification"] = std::string(to_string(scene.classification));
    document["shading"] = write_shading(scene.shading);
    document["gradient"] = std::string(to_string(scene.gradient));
    document["filter"] = std::string(to_string(scene.filter));
    document["optics"] = std::string(to_string(scene.optics));
    if (scene.optics == Optics::isosurface) document["isosurface"] = {{"values", scene.isosurfaces.values}};
    if (scene.average_range && scene.optics == Optics::average_intensity)
        document["average_intensity"] = {{"range", {scene.average_range->low, scene.average_range->high}}};
    if (scene.gradient_opacity) {
        json points = json::array();
        for (const GradientOpacityPoint& point : scene.gradient_opacity->points)
            points.push_back({{"value", point.gradient_magnitude}, {"alpha", point.alpha}});
        document["gradient_opacity"] = {{"points", points}};
    }
    document["shadows"] =
        scene.shadows ? json{{"quality", std::string(to_string(scene.shadows->quality))}} : json(false);
    document["sampling"] = {{"early_termination", scene.sampling.early_termination},
                            {"empty_space_skipping", scene.sampling.empty_space_skipping},
                            {"jitter", scene.sampling.jitter}};
    // An error budget stands instead of a step (the plan chooses the step): writing both would be refused.
    if (scene.sampling_max_error) document["sampling"]["max_error"] = *scene.sampling_max_error;
    else document["sampling"]["step"] = scene.sampling.step;
    document["preintegration"] = {{"resolution", scene.preintegration.resolution}};
    // The cut only when there is one: a scene without it reads back the same either way.
    if (scene.cut.crop) document["crop"] = {{"min", vec3(scene.cut.crop->min)}, {"max", vec3(scene.cut.crop->max)}};
    if (!scene.cut.clip_planes.empty()) {
        json planes = json::array();
        for (const ClipPlane& plane : scene.cut.clip_planes)
            planes.push_back({{"point", vec3(plane.point)}, {"normal", vec3(plane.normal)}});
        document["clip_planes"] = planes;
    }
    document["gl"] = {{"framebuffer", std::string(to_string(scene.gl.framebuffer))},
                      {"interpolate_slices", scene.gl.interpolate_slices}};
    document["camera"] = write_camera(scene.camera);
    document["image"] = {
        {"width", scene.image.width}, {"height", scene.image.height}, {"background", vec3(scene.image.background)}};
    document["renderer"] = std::string(to_string(scene.renderer));
    std::string text;
    format(document, 0, text);
    return text + "\n";
}

void write_scene(const Scene& scene, const std::filesystem::path& path) {
    const std::string text = scene_to_json(scene, path);
    std::ofstream file(path, std::ios::binary);
    if (file) file << text;
    if (!file) throw Error(path.string() + ": cannot write the scene file");
}

}  // namespace volren
