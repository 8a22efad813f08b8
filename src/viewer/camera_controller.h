#pragma once
// Mouse-driven camera: turntable orbit about the volume centre, zoom and pan, on top of the scene's camera setting.

#include <memory>

#include <glm/vec3.hpp>

#include <volren/core/camera.h>
#include <volren/core/scene.h>

namespace volren::viewer {

class CameraController {
public:
    /// Starts from the scene's camera (scene.volume must be loaded for the orbit form).
    explicit CameraController(const Scene& scene);

    /// Turntable: azimuth about the up axis, elevation towards it, in degrees (elevation kept within +-89.9).
    void orbit(double azimuth_degrees, double elevation_degrees);
    /// factor > 1 magnifies.
    void zoom(double factor);
    /// Moves the camera and its target across the view by fractions of the view height.
    void pan(double right_fraction, double up_fraction);
    void reset();

    /// The camera for an image of the given aspect (width / height).
    Camera camera() const;
    /// The setting to save in a scene: the orbit form while the view is one (orbit and zoom only), else explicit.
    CameraSetting setting() const;

private:
    void to_explicit();

    CameraSetting initial_;
    std::shared_ptr<const Volume> volume_;  ///< what the orbit fits (its world centre and bounding sphere)
    bool orbit_form_;
    OrbitView orbit_view_;
    Camera explicit_;
};

}  // namespace volren::viewer
