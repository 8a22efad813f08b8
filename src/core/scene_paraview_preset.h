#pragma once
// Internal: the scene's "paraview_preset" transfer function type (docs/scene-format.md).

#include <filesystem>

#include <nlohmann/json.hpp>

#include <volren/core/transfer_function.h>

#include "scene_json.h"

namespace volren::scene_json {

/// Reads {"type": "paraview_preset", "path", "name", "range", "opacity_unit_distance"}; the path resolves against
/// base. Errors name the scene file and key, and the preset file's own problem.
TransferFunction1D read_paraview_preset_function(const Reader& reader, const nlohmann::json& object,
                                                 const std::filesystem::path& base);

}  // namespace volren::scene_json
