#pragma once
// View-aligned slice polygons for 3D-texture slicing: which planes cut the volume's box, and the polygon each one
// cuts out of it. Pure CPU geometry, no OpenGL; the gl3d renderer turns the polygons into triangle fans.

#include <vector>

#include <glm/vec3.hpp>

namespace volren::gl {

/// The intersection of the plane dot(normal, x) = offset with the closed axis-aligned box [box_min, box_max],
/// as a convex polygon of 3 to 6 vertices ordered counter-clockwise when seen from the side `normal` points
/// to (i.e. looking along -normal). Empty when the plane misses the box or touches it only in an edge or a
/// corner (fewer than 3 distinct vertices). normal must be non-zero (it need not be unit length).
///
/// A plane that contains a face returns the face rectangle. A flat box (box_min == box_max on one axis) is a
/// rectangle: the result is that rectangle when the plane contains it and empty otherwise (a segment). Points
/// closer than about 1e-9 of the box diagonal are merged, and a vertex within that distance of the line through
/// its neighbours is dropped, so no two vertices coincide and the polygon is strictly convex.
std::vector<glm::dvec3> slice_polygon(const glm::dvec3& box_min, const glm::dvec3& box_max, const glm::dvec3& normal,
                                      double offset);

/// Offsets of view-aligned slice planes through the box, perpendicular to view_direction (unit), spaced
/// `spacing` world units apart, ordered back to front as seen by a camera looking along view_direction
/// (the first slice is the farthest). Slices lie at offsets k*spacing + phase (k integer, phase in [0, spacing))
/// strictly inside the box's extent along the direction.
///
/// An offset is the plane's dot(view_direction, x), so slice_polygon(box_min, box_max, view_direction, offset)
/// gives each slice's polygon; the offsets therefore decrease. A phase outside [0, spacing) is reduced modulo
/// spacing (it describes the same planes). Throws std::invalid_argument when spacing is not a positive finite
/// number, phase is not finite, the slice count would exceed 1e6, or the offsets are too large relative to
/// spacing to be told apart in double precision (|offset / spacing| above 2^52).
std::vector<double> slice_offsets(const glm::dvec3& box_min, const glm::dvec3& box_max,
                                  const glm::dvec3& view_direction, double spacing, double phase = 0.0);

}  // namespace volren::gl
