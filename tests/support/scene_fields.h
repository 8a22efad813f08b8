#pragma once
// Test support: two scenes compared field by field, by hand, independently of the scene writer, and a scene of the
// same shape (the same variant alternatives, optionals set and list lengths) holding every default, so that a test
// can check that its inputs set each field to something other than its default.

#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <volren/core/scene.h>

namespace volren::test {

/// The fields compared and those that differ, each named by its path in the scene ("sampling.jitter",
/// "transfer_function.points.alpha"; list elements share one name).
class SceneFieldDifferences {
public:
    SceneFieldDifferences(const Scene& expected, const Scene& actual) { scene(expected, actual); }
    const std::set<std::string>& compared() const { return compared_; }
    const std::set<std::string>& differing() const { return differing_; }
    /// One line per differing value: "name: expected vs actual".
    const std::string& report() const { return report_; }

private:
    template <class T>
    static std::string text(const T& value) {
        std::ostringstream out;
        if constexpr (std::is_enum_v<T>) out << static_cast<int>(value);
        else if constexpr (std::is_same_v<T, glm::dvec2> || std::is_same_v<T, glm::dvec3> ||
                           std::is_same_v<T, glm::ivec3>) {
            out << "[";
            for (int c = 0; c < T::length(); ++c)
                out << (c ? ", " : "") << value[c];
            out << "]";
        } else out << value;
        return out.str();
    }
    template <class T>
    void field(const std::string& name, const T& expected, const T& actual) {
        compared_.insert(name);
        if (expected == actual) return;
        differing_.insert(name);
        report_ += name + ": " + text(expected) + " vs " + text(actual) + "\n";
    }
    // A path written relative to another file: the same file, not the same string.
    void path(const std::string& name, const std::filesystem::path& expected, const std::filesystem::path& actual) {
        const auto normal = [](const std::filesystem::path& p) {
            return p.empty() ? std::string() : std::filesystem::absolute(p).lexically_normal().string();
        };
        field(name, normal(expected), normal(actual));
    }
    // Variants and optionals: the alternative first; the members only when both hold the same one.
    template <class... T>
    bool same_alternative(const std::string& name, const std::variant<T...>& expected,
                          const std::variant<T...>& actual) {
        field(name + ".alternative", expected.index(), actual.index());
        return expected.index() == actual.index();
    }
    template <class T>
    bool both_set(const std::string& name, const std::optional<T>& expected, const std::optional<T>& actual) {
        field(name + ".set", expected.has_value(), actual.has_value());
        return expected && actual;
    }
    template <class T, class Compare>
    void list(const std::string& name, const std::vector<T>& expected, const std::vector<T>& actual, Compare compare) {
        field(name + ".size", expected.size(), actual.size());
        for (std::size_t n = 0; n < expected.size() && n < actual.size(); ++n)
            compare(expected[n], actual[n]);
    }

    void volume_source(const VolumeSource& e, const VolumeSource& a) {
        if (!same_alternative("volume", e, a)) return;
        if (const auto* file = std::get_if<VolumeFromFile>(&e)) {
            const auto& back = std::get<VolumeFromFile>(a);
            path("volume.path", file->path, back.path);
            field("volume.series", file->series, back.series);
            return field("volume.time", file->time_frame, back.time_frame);
        }
        if (const auto* raw = std::get_if<RawVolumeDescription>(&e)) {
            const auto& back = std::get<RawVolumeDescription>(a);
            path("volume.raw", raw->path, back.path);
            field("volume.raw.dims", raw->dims, back.dims);
            field("volume.raw.type", raw->type, back.type);
            field("volume.raw.spacing", raw->spacing, back.spacing);
            field("volume.raw.origin", raw->origin, back.origin);
            field("volume.raw.endian", raw->endian, back.endian);
            field("volume.raw.offset", raw->offset, back.offset);
            return;
        }
        const auto& generated = std::get<VolumeFromGenerator>(e);
        const auto& back = std::get<VolumeFromGenerator>(a);
        field("volume.generate", generated.name, back.name);
        field("volume.generate.dims", generated.options.dims, back.options.dims);
        field("volume.generate.type", generated.options.type, back.options.type);
        field("volume.generate.spacing", generated.options.spacing, back.options.spacing);
        field("volume.generate.origin", generated.options.origin, back.options.origin);
        field("volume.generate.value", generated.options.value, back.options.value);
        field("volume.generate.axis", generated.options.axis, back.options.axis);
    }

    void transfer_function_2d(const TransferFunction2D& e, const TransferFunction2D& a) {
        if (!same_alternative("transfer_function_2d", e, a)) return;
        if (const auto* contours = std::get_if<IsovalueContours>(&e))
            return list("transfer_function.surfaces", contours->surfaces, std::get<IsovalueContours>(a).surfaces,
                        [&](const IsovalueSurface& x, const IsovalueSurface& y) {
                            field("transfer_function.surfaces.value", x.value, y.value);
                            field("transfer_function.surfaces.rgb", x.rgb, y.rgb);
                            field("transfer_function.surfaces.alpha", x.alpha, y.alpha);
                            field("transfer_function.surfaces.width", x.width, y.width);
                        });
        if (const auto* regions = std::get_if<RegionBoundaries>(&e))
            return list("transfer_function.materials", regions->materials, std::get<RegionBoundaries>(a).materials,
                        [&](const RegionMaterial& x, const RegionMaterial& y) {
                            field("transfer_function.materials.value", x.value, y.value);
                            field("transfer_function.materials.rgb", x.rgb, y.rgb);
                            field("transfer_function.materials.alpha", x.alpha, y.alpha);
                        });
        list("transfer_function.widgets", std::get<Widgets2D>(e).widgets, std::get<Widgets2D>(a).widgets,
             [&](const Widget2D& x, const Widget2D& y) {
                 field("transfer_function.widgets.shape", x.shape, y.shape);
                 field("transfer_function.widgets.value", x.value_range, y.value_range);
                 field("transfer_function.widgets.gradient_magnitude", x.gradient_range, y.gradient_range);
                 field("transfer_function.widgets.rgb", x.rgb, y.rgb);
                 field("transfer_function.widgets.alpha", x.alpha, y.alpha);
             });
    }

    void camera(const CameraSetting& e, const CameraSetting& a) {
        if (!same_alternative("camera", e, a)) return;
        if (const auto* camera = std::get_if<Camera>(&e)) {
            const auto& back = std::get<Camera>(a);
            field("camera.projection", camera->projection, back.projection);
            field("camera.position", camera->position, back.position);
            field("camera.look_at", camera->look_at, back.look_at);
            field("camera.up", camera->up, back.up);
            field("camera.height", camera->height, back.height);
            field("camera.fov_y", camera->fov_y, back.fov_y);
            return;
        }
        const auto& view = std::get<OrbitView>(e);
        const auto& back = std::get<OrbitView>(a);
        field("camera.azimuth", view.azimuth, back.azimuth);
        field("camera.elevation", view.elevation, back.elevation);
        field("camera.zoom", view.zoom, back.zoom);
        field("camera.orbit.projection", view.projection, back.projection);
        field("camera.orbit.fov_y", view.fov_y, back.fov_y);
    }

    void scene(const Scene& e, const Scene& a) {
        // Scene::source is where each was read from, and Scene::volume is not loaded by the parser: neither is
        // a setting.
        volume_source(e.volume_source, a.volume_source);
        list("transfer_function.points", e.transfer_function.points, a.transfer_function.points,
             [&](const TransferFunctionPoint& x, const TransferFunctionPoint& y) {
                 field("transfer_function.points.value", x.value, y.value);
                 field("transfer_function.points.rgb", x.rgb, y.rgb);
                 field("transfer_function.points.alpha", x.alpha, y.alpha);
             });
        field("transfer_function.opacity_unit_distance", e.transfer_function.opacity_unit_distance,
              a.transfer_function.opacity_unit_distance);
        if (both_set("transfer_function_2d", e.transfer_function_2d, a.transfer_function_2d))
            transfer_function_2d(*e.transfer_function_2d, *a.transfer_function_2d);
        if (both_set("gradient_opacity", e.gradient_opacity, a.gradient_opacity))
            list("gradient_opacity.points", e.gradient_opacity->points, a.gradient_opacity->points,
                 [&](const GradientOpacityPoint& x, const GradientOpacityPoint& y) {
                     field("gradient_opacity.points.value", x.gradient_magnitude, y.gradient_magnitude);
                     field("gradient_opacity.points.alpha", x.alpha, y.alpha);
                 });
        field("classification", e.classification, a.classification);
        field("optics", e.optics, a.optics);
        list("isosurface.values", e.isosurfaces.values, a.isosurfaces.values,
             [&](double x, double y) { field("isosurface.values.value", x, y); });
        if (both_set("average_intensity", e.average_range, a.average_range)) {
            field("average_intensity.low", e.average_range->low, a.average_range->low);
            field("average_intensity.high", e.average_range->high, a.average_range->high);
        }
        if (both_set("shadows", e.shadows, a.shadows)) field("shadows.quality", e.shadows->quality, a.shadows->quality);
        if (both_set("shading", e.shading, a.shading)) {
            field("shading.ambient", e.shading->ambient, a.shading->ambient);
            field("shading.diffuse", e.shading->diffuse, a.shading->diffuse);
            field("shading.specular", e.shading->specular, a.shading->specular);
            field("shading.shininess", e.shading->shininess, a.shading->shininess);
            field("shading.headlight", e.shading->headlight, a.shading->headlight);
            field("shading.light", e.shading->light_direction, a.shading->light_direction);
        }
        field("gradient", e.gradient, a.gradient);
        field("filter", e.filter, a.filter);
        field("sampling.step", e.sampling.step, a.sampling.step);
        field("sampling.early_termination", e.sampling.early_termination, a.sampling.early_termination);
        field("sampling.empty_space_skipping", e.sampling.empty_space_skipping, a.sampling.empty_space_skipping);
        field("sampling.jitter", e.sampling.jitter, a.sampling.jitter);
        if (both_set("sampling.max_error", e.sampling_max_error, a.sampling_max_error))
            field("sampling.max_error.value", *e.sampling_max_error, *a.sampling_max_error);
        field("preintegration.resolution", e.preintegration.resolution, a.preintegration.resolution);
        if (both_set("crop", e.cut.crop, a.cut.crop)) {
            field("crop.min", e.cut.crop->min, a.cut.crop->min);
            field("crop.max", e.cut.crop->max, a.cut.crop->max);
        }
        list("clip_planes", e.cut.clip_planes, a.cut.clip_planes, [&](const ClipPlane& x, const ClipPlane& y) {
            field("clip_planes.point", x.point, y.point);
            field("clip_planes.normal", x.normal, y.normal);
        });
        field("gl.framebuffer", e.gl.framebuffer, a.gl.framebuffer);
        field("gl.interpolate_slices", e.gl.interpolate_slices, a.gl.interpolate_slices);
        camera(e.camera, a.camera);
        field("image.width", e.image.width, a.image.width);
        field("image.height", e.image.height, a.image.height);
        field("image.background", e.image.background, a.image.background);
        field("renderer", e.renderer, a.renderer);
    }

    std::set<std::string> compared_, differing_;
    std::string report_;
};

/// A default Scene of the same shape as scene: the same alternatives of its variants, its optionals set where the
/// scene's are (to their defaults) and its lists as long, of default elements.
inline Scene defaults_shaped_like(const Scene& scene) {
    Scene defaults;
    std::visit([&](const auto& source) { defaults.volume_source = std::decay_t<decltype(source)>{}; },
               scene.volume_source);
    defaults.transfer_function.points.resize(scene.transfer_function.points.size());
    if (scene.transfer_function_2d) {
        std::visit([&](const auto& function) { defaults.transfer_function_2d = std::decay_t<decltype(function)>{}; },
                   *scene.transfer_function_2d);
        if (const auto* contours = std::get_if<IsovalueContours>(&*scene.transfer_function_2d))
            std::get<IsovalueContours>(*defaults.transfer_function_2d).surfaces.resize(contours->surfaces.size());
        if (const auto* regions = std::get_if<RegionBoundaries>(&*scene.transfer_function_2d))
            std::get<RegionBoundaries>(*defaults.transfer_function_2d).materials.resize(regions->materials.size());
        if (const auto* widgets = std::get_if<Widgets2D>(&*scene.transfer_function_2d))
            std::get<Widgets2D>(*defaults.transfer_function_2d).widgets.resize(widgets->widgets.size());
    }
    if (scene.gradient_opacity) {
        defaults.gradient_opacity = GradientOpacity{};
        defaults.gradient_opacity->points.resize(scene.gradient_opacity->points.size());
    }
    if (scene.shadows) defaults.shadows = Shadows{};
    if (scene.shading) defaults.shading = PhongShading{};
    if (scene.sampling_max_error) defaults.sampling_max_error = 0.0;
    if (scene.cut.crop) defaults.cut.crop = CropBox{};
    defaults.isosurfaces.values.resize(scene.isosurfaces.values.size());
    if (scene.average_range) defaults.average_range = AverageIntensityRange{};
    defaults.cut.clip_planes.resize(scene.cut.clip_planes.size());
    std::visit([&](const auto& camera) { defaults.camera = std::decay_t<decltype(camera)>{}; }, scene.camera);
    return defaults;
}

}  // namespace volren::test
