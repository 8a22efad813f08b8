#pragma once
// Half-angle slicing for shadows on gl3d (Kniss, Kindlmann & Hansen 2002, "Multidimensional transfer functions for
// interactive volume rendering", section 5; Kniss et al. 2003, "A model for volume lighting and modeling"; GPU Gems
// ch. 39, section 39.5.1). Slices are perpendicular to the vector halfway between the view direction and the
// light's direction of travel (or between the inverted view direction and it, when the light shines towards the
// viewer), so that the same slices are sorted both for the eye and for the light: each slice is drawn into the eye
// buffer, reading the light buffer's transmittance, then into the light buffer. Pure CPU geometry, no OpenGL.

#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace volren::gl {

struct HalfAngleSlicing {
    /// Unit normal of the slices, pointing the way the light travels (dot(normal, -to_light) > 0): the slices are
    /// drawn in increasing dot(normal, x), nearest the light first.
    glm::dvec3 normal{0.0};
    /// True when the light comes from the viewer's side: the slices then go front to back for the eye, which
    /// composites "under"; false when it comes from behind the volume: back to front, "over".
    bool eye_front_to_back = true;
    /// World distance between slices along the normal: step_world * |dot(normal, view)|, so that both the central
    /// view ray and the light's rays cross the slices step_world apart (the bisector makes the same angle with
    /// both), and the tables corrected for step_world hold for both passes.
    double spacing = 0.0;
};

/// view_direction: unit, from the camera into the scene; to_light: unit, from the scene towards the light;
/// step_world > 0.
HalfAngleSlicing half_angle_slicing(const glm::dvec3& view_direction, const glm::dvec3& to_light, double step_world);

/// Offsets of the slicing's planes through the box, nearest the light first; each plane is
/// dot(-normal, x) = offset, i.e. slice_polygon(box_min, box_max, -slicing.normal, offset).
std::vector<double> half_angle_offsets(const glm::dvec3& box_min, const glm::dvec3& box_max,
                                       const HalfAngleSlicing& slicing, double phase = 0.0);

/// True when every corner of the box lies on the side of the plane through eye (perpendicular to the slices) that
/// the eye's compositing order expects, so that every perspective ray into the box crosses the slices in that order.
/// False for an eye inside the box or close beside it at a grazing angle.
bool slices_sorted_for_eye(const glm::dvec3& box_min, const glm::dvec3& box_max, const HalfAngleSlicing& slicing,
                           const glm::dvec3& eye);

/// The light buffer's view-projection: an orthographic projection along -to_light of a sphere of the given radius
/// around the origin onto clip space [-1,1]^2 (depth inside [-1,1] too). Positions are relative to the sphere's centre.
glm::dmat4 light_view_projection(const glm::dvec3& to_light, double radius);

/// The light buffer's side in texels: one texel per `stride` times the smallest voxel spacing across the sphere's
/// diameter (the CPU light volume's resolution: one cell per stride voxels), at least 16, at most max_size.
int light_buffer_size(double radius, double smallest_spacing, int stride, int max_size);

}  // namespace volren::gl
