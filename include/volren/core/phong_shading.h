#pragma once
// The shading model of the emissive optical models (docs/effects.md).

#include <glm/vec3.hpp>

#include <volren/core/volume_grid.h>

namespace volren {

/// Blinn-Phong with a white light: colour * (ambient + diffuse * max(N.L, 0)) + specular * max(N.H, 0)^shininess,
/// N the unit negated gradient turned towards the viewer (two-sided); a zero gradient gives ambient + diffuse.
struct PhongShading {
    double ambient = 0.2;
    double diffuse = 0.7;
    double specular = 0.3;
    double shininess = 20.0;
    bool headlight = true;                ///< light from the camera, along the view direction
    glm::dvec3 light_direction{0, 0, 1};  ///< when !headlight: unit vector from the scene towards the light (world)

    /// The same shading with the light direction turned into a volume's frame (Volume::to_frame_direction), where
    /// the renderers shade: a gradient g in the frame is D g in the world, and dot(D g, l) = dot(g, D^T l).
    PhongShading in_frame_of(const VolumeGrid& volume) const {
        PhongShading turned = *this;
        turned.light_direction = volume.to_frame_direction(light_direction);
        return turned;
    }
};

}  // namespace volren
