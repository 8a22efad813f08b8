#pragma once
// ParaView colour-map presets (the JSON that ParaView's "Import/Export presets" reads and writes), as volren
// transfer functions.
//
// A preset file is a JSON array of objects; volren reads from each:
//   "Name"       string, required
//   "ColorSpace" string, optional, "RGB" (the default) only: volren interpolates colours linearly in RGB
//   "RGBPoints"  [x, r, g, b, x, r, g, b, ...], required, x non-decreasing, r, g, b in [0, 1]
//   "Points"     [x, opacity, midpoint, sharpness, ...], optional, x non-decreasing, opacity in [0, 1];
//                midpoint 0.5 and sharpness 0 (ParaView's linear segment) only
// Other keys ParaView writes ("Creator", "NanColor", "IndexedColors", ...) are ignored. Colours are taken as the
// numbers they are (volren's images store linear values without a gamma, docs/scene-format.md).

#include <filesystem>
#include <string>
#include <vector>

#include <volren/core/transfer_function.h>

namespace volren {

struct ParaviewPreset {
    std::string name;
    std::vector<double> rgb_points;      ///< x, r, g, b per point
    std::vector<double> opacity_points;  ///< x, opacity, midpoint, sharpness per point; empty: none given
};

/// Parses a preset file's text. label names it in errors ("file.json: [2].RGBPoints: ..."). Throws volren::Error.
std::vector<ParaviewPreset> parse_paraview_presets(const std::string& json_text, const std::string& label);

/// Reads a preset file. Throws volren::Error naming the file.
std::vector<ParaviewPreset> read_paraview_presets(const std::filesystem::path& path);

/// The preset called name; with an empty name, the file's only preset. Throws volren::Error naming the file when
/// there is no such preset, or when name is empty and the file holds several.
const ParaviewPreset& find_paraview_preset(const std::vector<ParaviewPreset>& presets, const std::string& name,
                                           const std::string& label);

/// The preset as a 1D transfer function: points at the union of the colour and opacity positions, each holding
/// the colour and opacity both piecewise-linear curves give there (exact, steps kept). Requires opacity points:
/// throws volren::Error naming label and the preset otherwise.
TransferFunction1D to_transfer_function(const ParaviewPreset& preset, const std::string& label);

/// A transfer function as a preset: one RGBPoints and one Points entry per control point (midpoint 0.5,
/// sharpness 0), so to_transfer_function() gives the function back.
ParaviewPreset to_paraview_preset(const TransferFunction1D& function, const std::string& name);

/// A preset file holding the given presets, as ParaView writes them (ColorSpace "RGB").
std::string paraview_presets_to_json(const std::vector<ParaviewPreset>& presets);

/// Writes paraview_presets_to_json() to path. Throws volren::Error naming the path when it cannot be written.
void write_paraview_presets(const std::vector<ParaviewPreset>& presets, const std::filesystem::path& path);

}  // namespace volren
