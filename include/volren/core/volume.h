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

/// Voxel values in contiguous x-fastest order (index i + nx*(j + ny*k)).
///
/// Placement (ITK's and DICOM's index-to-physical convention, in volren's world frame, LPS: docs/formats.md):
/// voxel (i,j,k) sits at world position origin + D * (i*sx, j*sy, k*sz), where D, the direction matrix, has the
/// world direction of index axis a as its column a and is orthonormal (a rotation, or a rotation and a reflection).
/// Spacing is positive on every axis.
///
/// The renderers work in the volume's own frame: the world turned by D^T about the origin, in which the volume is
/// the axis-aligned box bounds_min() .. bounds_max() = origin .. origin + (dims-1)*spacing. Cameras and lights go
/// into that frame through to_frame() and to_frame_direction(); with D the identity the frame is the world.
class Volume {
public:
    /// A zero-filled volume. Throws volren::Error for non-positive dims or spacing, or a size that overflows.
    Volume(glm::ivec3 dims, ScalarType type, glm::dvec3 spacing = glm::dvec3(1.0), glm::dvec3 origin = glm::dvec3(0.0));

    glm::ivec3 dims() const { return dims_; }
    ScalarType type() const { return type_; }
    glm::dvec3 spacing() const { return spacing_; }
    glm::dvec3 origin() const { return origin_; }
    void set_spacing(glm::dvec3 spacing);
    void set_origin(glm::dvec3 origin);
    glm::dmat3 direction() const { return direction_; }
    /// Throws volren::Error unless the columns are unit length and mutually orthogonal within 1e-6
    /// (a sheared grid is not a rotation and must be resampled before it becomes a Volume).
    void set_direction(const glm::dmat3& direction);
    /// True when D is the identity (every reader's default): the frame is the world.
    bool axis_aligned() const { return axis_aligned_; }

    std::size_t voxel_count() const { return voxel_count_; }
    std::size_t size_bytes() const { return voxel_count_ * scalar_size(type_); }

    /// Linear index of voxel (i,j,k); no bounds check.
    std::size_t index(int i, int j, int k) const {
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(dims_.x) *
                   (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims_.y) * static_cast<std::size_t>(k));
    }
    /// The value of voxel (i,j,k) converted to double; asserts the index is inside.
    double value(int i, int j, int k) const;
    /// The value of the voxel with linear index n converted to double.
    double value(std::size_t n) const;
    /// Stores v (rounded and clamped to the type's range for integer types) into voxel (i,j,k).
    void set_value(int i, int j, int k, double v);

    /// Voxel (i,j,k)'s position in the volume's frame (origin + ijk * spacing) and in the world.
    glm::dvec3 frame_position(int i, int j, int k) const { return origin_ + glm::dvec3(i, j, k) * spacing_; }
    glm::dvec3 world_position(int i, int j, int k) const { return to_world(frame_position(i, j, k)); }
    /// The volume's box in its own frame.
    glm::dvec3 bounds_min() const { return origin_; }
    glm::dvec3 bounds_max() const { return origin_ + glm::dvec3(dims_ - 1) * spacing_; }
    /// The box's centre in the world, and the world's axis-aligned box around the (possibly turned) volume.
    glm::dvec3 world_centre() const { return to_world(0.5 * (bounds_min() + bounds_max())); }
    glm::dvec3 world_bounds_min() const;
    glm::dvec3 world_bounds_max() const;

    /// World <-> frame: p_world = origin + D (p_frame - origin). Directions turn by D and D^T. With D the
    /// identity each returns its argument unchanged, bit for bit (so an axis-aligned volume renders as before).
    glm::dvec3 to_frame(const glm::dvec3& world) const {
        return axis_aligned_ ? world : origin_ + to_frame_direction(world - origin_);
    }
    glm::dvec3 to_world(const glm::dvec3& frame) const {
        return axis_aligned_ ? frame : origin_ + to_world_direction(frame - origin_);
    }
    glm::dvec3 to_frame_direction(const glm::dvec3& world) const {
        return axis_aligned_ ? world : glm::transpose(direction_) * world;
    }
    glm::dvec3 to_world_direction(const glm::dvec3& frame) const { return axis_aligned_ ? frame : direction_ * frame; }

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
    glm::ivec3 dims_;
    ScalarType type_;
    glm::dvec3 spacing_;
    glm::dvec3 origin_;
    glm::dmat3 direction_{1.0};
    bool axis_aligned_ = true;
    std::size_t voxel_count_ = 0;
    std::vector<std::byte> storage_;
};

/// Bytes needed by a volume of these dims and type; std::nullopt when the product overflows 64 bits.
std::optional<std::uint64_t> volume_size_bytes(glm::ivec3 dims, ScalarType type);

}  // namespace volren
