#pragma once
// Writing a scene back as scene JSON (docs/scene-format.md): what the viewer's "Save scene" does.

#include <filesystem>
#include <string>

#include <volren/core/scene.h>

namespace volren {

/// The scene as JSON that parse_scene() reads back to an equal scene, so `volren render` reproduces it: every key
/// the parser accepts is written, with numbers at full (round-trip) precision. File paths (volume) are written
/// relative to destination's directory when they can be, else absolute. A 1d function's steps are written as
/// repeated values (the same function). The description is not part of Scene and is not written.
std::string scene_to_json(const Scene& scene, const std::filesystem::path& destination);

/// Writes scene_to_json(scene, path) to path. Throws volren::Error naming the path when it cannot be written.
void write_scene(const Scene& scene, const std::filesystem::path& path);

}  // namespace volren
