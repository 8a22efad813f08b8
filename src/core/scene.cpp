#include <volren/core/scene.h>

#include <volren/core/error.h>

namespace volren {

Volume load_scene_volume(const VolumeSource& source, const LoadOptions& load_options) {
    if (const auto* file = std::get_if<VolumeFromFile>(&source)) {
        LoadOptions options = load_options;
        if (file->time_frame >= 0) options.time_frame = file->time_frame;
        options.dicom_series = file->series;
        return load_volume(file->path, options);
    }
    if (const auto* raw = std::get_if<RawVolumeDescription>(&source)) return load_raw(*raw, load_options);
    const auto& generated = std::get<VolumeFromGenerator>(source);
    const glm::ivec3 dims = generated.options.dims;
    if (dims != glm::ivec3(0)) {
        const auto bytes = volume_size_bytes(dims, generated.options.type);
        if (!bytes || *bytes > load_options.max_memory_bytes)
            throw Error("generate: " + generated.name + " of the requested dims exceeds the memory budget");
    }
    Volume volume = generate(generated.name, generated.options);
    // Without dims the generator picks its own (at most 256x256x110), known only now: the budget holds for them too.
    if (volume.size_bytes() > load_options.max_memory_bytes)
        throw Error("generate: " + generated.name + " at its default dims exceeds the memory budget");
    return volume;
}

Camera resolve_camera(const Scene& scene) {
    if (const auto* camera = std::get_if<Camera>(&scene.camera)) return *camera;
    if (!scene.volume) throw Error("resolve_camera: the scene's volume is not loaded");
    return orbit_camera(std::get<OrbitView>(scene.camera), *scene.volume);
}

}  // namespace volren
