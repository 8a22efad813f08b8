#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include <volren/core/bricked_volume.h>
#include <volren/core/error.h>
#include <volren/core/scene.h>
#include <volren/core/scene_file.h>
#include <volren/core/volume_io.h>

#include "commands.h"
#include "memory_option.h"

namespace volren::cli {

std::uint64_t parse_memory_size(const std::string& text) {
    std::size_t used = 0;
    double value = 0.0;
    try {
        value = std::stod(text, &used);
    } catch (const std::exception&) {
        throw Error("--max-memory: '" + text + "' is not a size (e.g. 4096, 512M, 2G)");
    }
    const std::string suffix = text.substr(used);
    double scale = 1.0;
    if (suffix == "K" || suffix == "k") scale = 1024.0;
    else if (suffix == "M" || suffix == "m") scale = 1024.0 * 1024.0;
    else if (suffix == "G" || suffix == "g") scale = 1024.0 * 1024.0 * 1024.0;
    else if (!suffix.empty()) throw Error("--max-memory: unknown suffix '" + suffix + "' (use K, M or G)");
    if (!(value > 0.0) || value * scale > 1.8e19) throw Error("--max-memory: '" + text + "' is out of range");
    return static_cast<std::uint64_t>(value * scale);
}

namespace {
struct InfoArguments {
    std::string path;
    bool json = false;
    std::string max_memory;
    int time = -1;  // --time: the frame of a time series to describe (-1: frame 0)
    std::string series;
};

std::string vec3_text(glm::dvec3 v) {
    std::ostringstream out;
    out << std::setprecision(9) << v.x << " " << v.y << " " << v.z;
    return out.str();
}

int run_info(const InfoArguments& arguments) {
    LoadOptions options;
    if (!arguments.max_memory.empty()) options.max_memory_bytes = parse_memory_size(arguments.max_memory);
    options.dicom_series = arguments.series;
    const std::filesystem::path path(arguments.path);
    // A time series is described one frame at a time: --time's, else the first (the frame count is printed, so
    // nothing is hidden). A scene file names its volume and its frame (volume.time), and is the way to inspect a
    // raw file, whose layout only a scene can give.
    int frames = 1, frame = 0;
    // A volume file is loaded whole; a scene's volume may be read in place (over the budget: scene.h).
    Scene scene;
    if (path.extension() != ".json") {
        frames = time_frame_count(path);
        frame = std::max(arguments.time, 0);
        if (frames > 1 || arguments.time >= 0) options.time_frame = frame;
        scene.volume = std::make_shared<const Volume>(load_volume(path, options));
    } else {
        if (arguments.time >= 0) throw Error("--time: a scene picks its frame with volume.time");
        scene = load_scene(path, {}, options);
        if (const auto* file = std::get_if<VolumeFromFile>(&scene.volume_source)) {
            frames = time_frame_count(file->path);
            frame = std::max(file->time_frame, 0);
        }
    }
    const VolumeGrid& volume = volume_grid(scene);
    const ScalarType type = volume_type(scene);
    const VolumeStatistics stats = volume_statistics(scene);
    const glm::ivec3 dims = volume.dims();
    const glm::dmat3 direction = volume.direction();
    const glm::dvec3 world_min = volume.world_bounds_min(), world_max = volume.world_bounds_max();
    if (arguments.json) {
        const nlohmann::json line = {
            {"path", arguments.path},
            {"dims", {dims.x, dims.y, dims.z}},
            {"type", std::string(to_string(type))},
            {"spacing", {volume.spacing().x, volume.spacing().y, volume.spacing().z}},
            {"origin", {volume.origin().x, volume.origin().y, volume.origin().z}},
            // Column a: the world (LPS) direction of index axis a, as in ITK's and NRRD's "space directions".
            {"direction",
             {{direction[0].x, direction[0].y, direction[0].z},
              {direction[1].x, direction[1].y, direction[1].z},
              {direction[2].x, direction[2].y, direction[2].z}}},
            {"world_bounds", {{world_min.x, world_min.y, world_min.z}, {world_max.x, world_max.y, world_max.z}}},
            {"frames", frames},
            {"time", frame},
            {"min", stats.min},
            {"max", stats.max},
            {"nan_count", stats.nan_count},
            {"inf_count", stats.inf_count},
            {"read_in_place", scene.bricked_volume != nullptr}};
        std::cout << line.dump() << std::endl;
        return 0;
    }
    std::cout << "path:        " << arguments.path << "\n"
              << "dims:        " << dims.x << " x " << dims.y << " x " << dims.z << " (" << volume.voxel_count()
              << " voxels)\n"
              << "type:        " << to_string(type) << "\n";
    if (frames > 1) std::cout << "frames:      " << frames << " (a time series; showing frame " << frame << ")\n";
    std::cout << "spacing:     " << vec3_text(volume.spacing()) << "\n"
              << "origin:      " << vec3_text(volume.origin()) << "\n"
              << "direction:   i " << vec3_text(direction[0]) << ", j " << vec3_text(direction[1]) << ", k "
              << vec3_text(direction[2]) << (volume.axis_aligned() ? " (axis-aligned)" : "") << "\n"
              << "bounds:      " << vec3_text(world_min) << " .. " << vec3_text(world_max) << " (world, LPS)\n"
              << "value range: " << std::setprecision(9) << stats.min << " .. " << stats.max
              << (stats.finite_count == 0 ? " (no finite voxel)" : "") << "\n"
              << "NaN voxels:  " << stats.nan_count << "\n"
              << "Inf voxels:  " << stats.inf_count << "\n";
    if (scene.bricked_volume)
        std::cout << "storage:     read in place (over the memory budget), bricks of "
                  << scene.bricked_volume->layout().brick_size << "^3 voxels\n";
    return 0;
}
}  // namespace

Action add_info_command(CLI::App& app) {
    auto arguments = std::make_shared<InfoArguments>();
    CLI::App* command =
        app.add_subcommand("info", "Print a volume's dims, type, spacing, value range and NaN/Inf count");
    command->add_option("file", arguments->path, "Volume file or DICOM directory, or a scene JSON (its volume)")
        ->required();
    command->add_flag("--json", arguments->json, "Print one JSON line instead of text");
    command->add_option("--max-memory", arguments->max_memory, "Largest volume to load (bytes, or K/M/G)");
    command->add_option("--time", arguments->time, "Frame of a time series (4D NIfTI or NRRD) to describe (default 0)")
        ->check(CLI::NonNegativeNumber);
    command->add_option("--series", arguments->series,
                        "SeriesInstanceUID to read from a DICOM directory holding several series");
    return [arguments] { return run_info(*arguments); };
}

}  // namespace volren::cli
