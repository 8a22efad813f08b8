#pragma once
// Deterministic synthetic volumes for tests, demos and benchmarks.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>

#include <volren/core/volume.h>

namespace volren {

struct GeneratorOptions {
    /// Zero means the generator's default size (marschner_lobb 41^3, engine_like 256x256x110, others 64^3).
    glm::ivec3 dims{0};
    ScalarType type = ScalarType::uint8;
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    double value = 100.0;  ///< the value of "constant"
    int axis = 0;          ///< the axis "ramp" rises along (0 = x, 1 = y, 2 = z)
};

/// The names generate() accepts: marschner_lobb, sphere, constant, ramp, engine_like.
std::span<const std::string_view> generator_names();

/// Builds the named volume; values lie in 0..255 for every type (float32 keeps them unrounded).
/// Throws volren::Error for an unknown name or invalid options.
///  - marschner_lobb: Marschner & Lobb 1994 test signal, fM = 6, alpha = 0.25, over [-1,1]^3.
///  - sphere: 255 at the centre falling smoothly to 0 at 0.8 of the half-extent.
///  - constant: every voxel holds options.value.
///  - ramp: 0 at the first slice to 255 at the last along options.axis.
///  - engine_like: a CSG mechanical part of two materials (housing ~110, liners and shaft ~220) with mild noise.
Volume generate(std::string_view name, const GeneratorOptions& options = {});

/// The same volume written to a raw-encoded NRRD at path slab by slab, holding at most max_buffer_bytes of voxels
/// (at least one slice) at a time, so a volume larger than memory can be generated: its voxels equal generate()'s.
/// Throws volren::Error as generate() does, or naming path when writing fails.
struct GeneratedFile {
    glm::ivec3 dims{0};              ///< the volume's (options.dims, or the generator's default)
    std::uint64_t buffer_bytes = 0;  ///< the slab buffer held while writing
};
GeneratedFile generate_to_nrrd(std::string_view name, const GeneratorOptions& options,
                               const std::filesystem::path& path, std::uint64_t max_buffer_bytes);

}  // namespace volren
