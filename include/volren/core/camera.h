#pragma once
// Cameras: an explicit pinhole or orthographic camera, the orbit form that fits a volume, and per-pixel rays.

#include <glm/vec3.hpp>

#include <volren/core/ray.h>
#include <volren/core/volume_grid.h>

namespace volren {

enum class Projection { orthographic, perspective };

struct Camera {
    Projection projection = Projection::orthographic;
    glm::dvec3 position{0.0, 0.0, 1.0};
    glm::dvec3 look_at{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double height = 1.0;  ///< orthographic: the full view height in world units (width = height * W / H)
    double fov_y = 30.0;  ///< perspective: the vertical field of view in degrees

    /// The same view: every field equal (a frame rendered for one is the other's).
    bool operator==(const Camera&) const = default;
};

/// The orbit form: the camera circles the volume's centre and fits its bounds.
/// Azimuth 0, elevation 0 looks along +y from the -y side with +z up; positive azimuth turns the camera
/// counter-clockwise about +z (seen from above), positive elevation raises it towards +z.
struct OrbitView {
    double azimuth = 30.0;    ///< degrees
    double elevation = 20.0;  ///< degrees, within [-90, 90]
    double zoom = 1.0;        ///< > 1 magnifies
    Projection projection = Projection::orthographic;
    double fov_y = 30.0;  ///< perspective only, degrees
};

/// A camera for the orbit view whose image (at zoom 1, of aspect >= 1) holds the whole bounding sphere of the box.
Camera orbit_camera(const OrbitView& view, const glm::dvec3& bounds_min, const glm::dvec3& bounds_max);

/// The same, for a volume that may be turned in the world: the orbit circles its world centre (the bounding sphere
/// does not depend on the turn), with azimuth and elevation about the world's axes.
Camera orbit_camera(const OrbitView& view, const VolumeGrid& volume);

/// The rays of a W x H image. Pixel (i, j), i from the left and j from the top, takes its ray through the pixel
/// centre ((i + 0.5) / W, (j + 0.5) / H) of the view plane. Orthographic rays all share the direction
/// normalize(look_at - position) and start on the plane through the position; perspective rays start at it.
class CameraRays {
public:
    /// Throws volren::Error for a degenerate camera (position == look_at, up parallel to the view direction,
    /// non-positive height, fov_y outside (0, 180)) or a non-positive image size.
    CameraRays(const Camera& camera, int width, int height);

    Ray ray(double pixel_x, double pixel_y) const;  ///< continuous pixel coordinates; centres at +0.5
    Ray pixel_ray(int i, int j) const { return ray(i + 0.5, j + 0.5); }
    glm::dvec3 view_direction() const { return forward_; }
    Projection projection() const { return projection_; }
    glm::dvec3 position() const { return position_; }  ///< orthographic: the centre of the view plane
    glm::dvec3 right() const { return right_; }        ///< one image width, towards increasing i
    glm::dvec3 down() const { return down_; }          ///< one image height, towards increasing j

    /// The same rays in the frame of a volume (Volume::to_frame): every renderer marches there. The basis turns
    /// as vectors, so a direction matrix with a reflection keeps the image unmirrored; for an axis-aligned
    /// volume the rays are bit-identical.
    CameraRays in_frame_of(const VolumeGrid& volume) const;

private:
    Projection projection_;
    glm::dvec3 position_;
    glm::dvec3 forward_;
    glm::dvec3 right_;  ///< world length of one image width, pointing to increasing i
    glm::dvec3 down_;   ///< world length of one image height, pointing to increasing j
    double inverse_width_;
    double inverse_height_;
};

}  // namespace volren
