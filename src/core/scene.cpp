#include <volren/core/bricked_volume.h>
#include <volren/core/scene.h>

#include <volren/core/error.h>
#include <volren/core/voxel_file.h>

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

void load_scene_volume_into(Scene& scene, const LoadOptions& load_options) {
    std::optional<VoxelFileLayout> layout;
    if (const auto* file = std::get_if<VolumeFromFile>(&scene.volume_source)) {
        LoadOptions options = load_options;
        if (file->time_frame >= 0) options.time_frame = file->time_frame;
        options.dicom_series = file->series;
        layout = in_place_layout(file->path, options);
    } else if (const auto* raw = std::get_if<RawVolumeDescription>(&scene.volume_source)) {
        layout = in_place_layout(*raw);
    }
    scene.volume.reset();
    scene.bricked_volume.reset();
    if (layout && (load_options.read_in_place || layout->size_bytes() > load_options.max_memory_bytes)) {
        // Bricks for the scene's filter, with the ghosts gradients need (shading may be switched on later).
        const BrickSpec spec{load_options.brick_size, scene.filter, scene.gradient};
        scene.bricked_volume = std::make_shared<const BrickedVolume>(std::make_shared<const MappedVoxelFile>(*layout),
                                                                     spec, load_options.max_memory_bytes);
        return;
    }
    scene.volume = std::make_shared<const Volume>(load_scene_volume(scene.volume_source, load_options));
}

const VolumeGrid& volume_grid(const Scene& scene) {
    if (scene.volume) return *scene.volume;
    if (scene.bricked_volume) return scene.bricked_volume->grid();
    throw Error("the scene's volume is not loaded");
}

ScalarType volume_type(const Scene& scene) {
    if (scene.volume) return scene.volume->type();
    if (scene.bricked_volume) return scene.bricked_volume->type();
    throw Error("the scene's volume is not loaded");
}

VolumeStatistics volume_statistics(const Scene& scene) {
    if (scene.volume) return scene.volume->statistics();
    if (scene.bricked_volume) return scene.bricked_volume->statistics();
    throw Error("the scene's volume is not loaded");
}

Camera resolve_camera(const Scene& scene) {
    if (const auto* camera = std::get_if<Camera>(&scene.camera)) return *camera;
    if (!scene.volume && !scene.bricked_volume) throw Error("resolve_camera: the scene's volume is not loaded");
    return orbit_camera(std::get<OrbitView>(scene.camera), volume_grid(scene));
}

}  // namespace volren
