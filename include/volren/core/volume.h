#pragma once
// A regular scalar volume: the voxel grid every renderer samples.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <volren/core/volume_grid.h>

namespace volren {

enum class ScalarType { uint8, uint16, int16, float32 };

/// Bytes per voxel of a scalar type.
std::size_t scalar_size(ScalarType type);
/// "uint8", "uint16", "int16", "float32".
std::string_view to_string(ScalarType type);
/// The inverse of to_string; std::nullopt for an unknown name.
std::optional<ScalarType> parse_scalar_type(std::string_view name);

/// Value statistics over the finite voxels; NaN and Inf voxels are counted, not ranged.
struct VolumeStatistics {
    double min = 0.0;  ///< smallest finite value (0 when no voxel is finite)
    double max = 0.0;  ///< largest finite value (0 when no voxel is finite)
    std::uint64_t finite_count = 0;
    std::uint64_t nan_count = 0;
    std::uint64_t inf_count = 0;
};

/// A voxel grid (volume_grid.h: dims and placement) with its values in memory, in contiguous x-fastest order
/// (index i + nx*(j + ny*k)).
class Volume : public VolumeGrid {
public:
    /// A zero-filled volume. Throws volren::Error for non-positive dims or spacing, or a size that overflows.
    Volume(glm::ivec3 dims, ScalarType type, glm::dvec3 spacing = glm::dvec3(1.0), glm::dvec3 origin = glm::dvec3(0.0));

    ScalarType type() const { return type_; }
    std::size_t size_bytes() const { return voxel_count() * scalar_size(type_); }

    /// Linear index of voxel (i,j,k); no bounds check.
    std::size_t index(int i, int j, int k) const {
        const glm::ivec3 d = dims();
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(d.x) *
                   (static_cast<std::size_t>(j) + static_cast<std::size_t>(d.y) * static_cast<std::size_t>(k));
    }
    /// The value of voxel (i,j,k) converted to double; asserts the index is inside.
    double value(int i, int j, int k) const;
    /// The value of the voxel with linear index n converted to double.
    double value(std::size_t n) const;
    /// Stores v (rounded and clamped to the type's range for integer types) into voxel (i,j,k).
    void set_value(int i, int j, int k, double v);

    /// Raw storage, native byte order.
    std::span<std::byte> bytes() { return {storage_.data(), size_bytes()}; }
    std::span<const std::byte> bytes() const { return {storage_.data(), size_bytes()}; }
    /// Typed storage; T must match type() (asserted).
    template <class T>
    std::span<T> data();
    template <class T>
    std::span<const T> data() const;

    /// Value range and NaN/Inf counts; computed on every call (a full pass over the voxels).
    VolumeStatistics statistics() const;

private:
    ScalarType type_;
    std::vector<std::byte> storage_;
};

/// Bytes needed by a volume of these dims and type; std::nullopt when the product overflows 64 bits.
std::optional<std::uint64_t> volume_size_bytes(glm::ivec3 dims, ScalarType type);

}  // namespace volren
