#pragma once
// Reading a scene file (docs/scene-format.md): the JSON, its overrides (`--set`), every check of its keys, and the
// capability check of its renderer (renderer_capabilities.h).

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include <volren/core/scene.h>
#include <volren/core/volume_io.h>

namespace volren {

/// Parses scene JSON. Relative paths resolve against scene_path's directory. Each override is
/// "key.path=value" (value as JSON, or a bare string) applied before validation, as `volren render --set` does.
/// Unknown keys, wrong types and out-of-range values throw volren::Error naming the file and the key.
/// The volume is not loaded.
Scene parse_scene(std::string_view json_text, const std::filesystem::path& scene_path,
                  std::span<const std::string> overrides = {});

/// Reads and parses a scene file, then loads its volume.
Scene load_scene(const std::filesystem::path& scene_path, std::span<const std::string> overrides = {},
                 const LoadOptions& load_options = {});

}  // namespace volren
