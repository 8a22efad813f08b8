#pragma once
// Where a voxel grid sits in the world: its dims, spacing, origin and direction, and the maps between the world
// and the grid's own frame. A Volume (volume.h) is a grid with its voxels in memory; a BrickedVolume
// (bricked_volume.h) a grid whose voxels are read brick by brick. Renderers, cameras and shading need only this.

#include <cstddef>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

namespace volren {

/// Placement (ITK's and DICOM's index-to-physical convention, in volren's world frame, LPS: docs/formats.md):
/// voxel (i,j,k) sits at world position origin + D * (i*sx, j*sy, k*sz), where D, the direction matrix, has the
/// world direction of index axis a as its column a and is orthonormal (a rotation, or a rotation and a reflection).
/// Spacing is positive on every axis.
///
/// The renderers work in the grid's own frame: the world turned by D^T about the origin, in which the grid is
/// the axis-aligned box bounds_min() .. bounds_max() = origin .. origin + (dims-1)*spacing. Cameras and lights go
/// into that frame through to_frame() and to_frame_direction(); with D the identity the frame is the world.
class VolumeGrid {
public:
    /// Throws volren::Error for non-positive dims, or a spacing that is not positive and finite, or a non-finite
    /// origin.
    explicit VolumeGrid(glm::ivec3 dims, glm::dvec3 spacing = glm::dvec3(1.0), glm::dvec3 origin = glm::dvec3(0.0));

    glm::ivec3 dims() const { return dims_; }
    glm::dvec3 spacing() const { return spacing_; }
    glm::dvec3 origin() const { return origin_; }
    void set_spacing(glm::dvec3 spacing);
    void set_origin(glm::dvec3 origin);
    glm::dmat3 direction() const { return direction_; }
    /// Throws volren::Error unless the columns are unit length and mutually orthogonal within 1e-6
    /// (a sheared grid is not a rotation and must be resampled before it becomes a grid).
    void set_direction(const glm::dmat3& direction);
    /// True when D is the identity (every reader's default): the frame is the world.
    bool axis_aligned() const { return axis_aligned_; }

    /// dims.x * dims.y * dims.z (which may exceed what fits in memory: a bricked grid's).
    std::size_t voxel_count() const {
        return static_cast<std::size_t>(dims_.x) * static_cast<std::size_t>(dims_.y) *
               static_cast<std::size_t>(dims_.z);
    }

    /// Voxel (i,j,k)'s position in the grid's frame (origin + ijk * spacing) and in the world.
    glm::dvec3 frame_position(int i, int j, int k) const { return origin_ + glm::dvec3(i, j, k) * spacing_; }
    glm::dvec3 world_position(int i, int j, int k) const { return to_world(frame_position(i, j, k)); }
    /// The grid's box in its own frame.
    glm::dvec3 bounds_min() const { return origin_; }
    glm::dvec3 bounds_max() const { return origin_ + glm::dvec3(dims_ - 1) * spacing_; }
    /// The box's centre in the world, and the world's axis-aligned box around the (possibly turned) grid.
    glm::dvec3 world_centre() const { return to_world(0.5 * (bounds_min() + bounds_max())); }
    glm::dvec3 world_bounds_min() const;
    glm::dvec3 world_bounds_max() const;

    /// World <-> frame: p_world = origin + D (p_frame - origin). Directions turn by D and D^T. With D the
    /// identity each returns its argument unchanged, bit for bit (so an axis-aligned grid renders as before).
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

    /// The grid alone (dims and placement), e.g. of a Volume.
    const VolumeGrid& grid() const { return *this; }

private:
    glm::ivec3 dims_;
    glm::dvec3 spacing_;
    glm::dvec3 origin_;
    glm::dmat3 direction_{1.0};
    bool axis_aligned_ = true;
};

}  // namespace volren
