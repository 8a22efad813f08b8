#pragma once
// Cropping and clipping ("crop" and "clip_planes" in the scene, docs/scene-format.md): the part of the volume that
// is rendered, as half-spaces every renderer tests the same way, and a ray's interval through it.
//
// The sample lattice stays the uncut one: a cut shortens a ray's interval, never moves its samples. The renderers
// weight the partial segment at a cut as they weight the one at the volume's faces.

#include <optional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <volren/core/ray.h>
#include <volren/core/volume_grid.h>

namespace volren {

/// "crop": the world-space box [min, max] (axis-aligned in the world, like VTK's cropping region); what lies
/// outside it is not rendered.
struct CropBox {
    glm::dvec3 min{0.0};
    glm::dvec3 max{0.0};
};

/// One of "clip_planes": keeps the half-space the normal points into, normal . (x - point) >= 0 (world).
struct ClipPlane {
    glm::dvec3 point{0.0};
    glm::dvec3 normal{0.0, 0.0, 1.0};  ///< non-zero; need not be unit length
};

/// At most this many clip planes, as VTK's mappers allow (glray and the slicing shaders keep them in uniforms).
inline constexpr int max_clip_planes = 6;

/// The half-space normal . x + offset >= 0.
struct HalfSpace {
    glm::dvec3 normal{0.0};
    double offset = 0.0;
    double signed_value(const glm::dvec3& x) const { return normal.x * x.x + normal.y * x.y + normal.z * x.z + offset; }
};

/// A scene's cut: the crop box and the clip planes, in world coordinates.
struct CutRegion {
    std::optional<CropBox> crop;
    std::vector<ClipPlane> clip_planes;
    bool empty() const { return !crop && clip_planes.empty(); }
};

/// The cut as half-spaces in the grid's index space (voxel (i,j,k) at (i,j,k)), where the renderers march: six for
/// the crop box, one per clip plane. World x = origin + D S i (volume_grid.h), so n . x + c >= 0 becomes
/// (S D^T n) . i + (n . origin + c) >= 0; a ray in index space keeps its world-distance parameter.
std::vector<HalfSpace> index_space_half_spaces(const CutRegion& cut, const VolumeGrid& grid);

/// [interval.t_enter, interval.t_exit] of origin + t * direction narrowed to where every half-space holds, or
/// nullopt when nothing of it is left (an interval of length 0 is kept: the callers treat it as a miss). A ray
/// parallel to a plane is kept or dropped whole by which side its origin lies on.
std::optional<RayInterval> cut_interval(const Ray& ray, RayInterval interval, std::span<const HalfSpace> half_spaces);

/// Whether the crop box and the grid's box share any volume: a crop box beside the volume leaves nothing to
/// render, which the scene parser reports rather than rendering the background alone.
bool crop_overlaps(const CropBox& crop, const VolumeGrid& grid);

}  // namespace volren
