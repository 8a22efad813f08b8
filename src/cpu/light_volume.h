#pragma once
// Internal: the light-transmittance volume behind shadows (thesis eq. 3.7).
//
// Each cell holds the transmittance exp(-integral of extinction) from its position to where a ray towards a
// directional light leaves the volume. It is built by one sweep through the volume, slice by slice away from the
// light along the axis the light direction is most aligned with (Behrens & Ratering 1998, "Adding shadows to a
// texture-based volume renderer"): a cell's transmittance is that of the point one slice nearer the light,
// bilinearly interpolated in the previous slice, times the slab between them. The cost is one pass over the cells,
// never a ray per sample.

#include <cstddef>
#include <functional>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "reconstruction.h"

namespace volren::cpu {

class LightVolume {
public:
    LightVolume() = default;
    /// grid: the volume's voxel grid; spacing: world size of a voxel; to_light: unit world vector towards the light;
    /// stride: voxels per light cell along each axis (1, 2 or 4); extinction(n): extinction coefficient (per world
    /// unit, finite, >= 0) at voxel n. Light cells sit on every stride-th voxel (the last clamped to the far face).
    LightVolume(const SampleGrid& grid, glm::dvec3 spacing, glm::dvec3 to_light, int stride,
                const std::function<float(std::size_t voxel)>& extinction);

    /// Trilinearly interpolated transmittance towards the light at index-space position p (inside the volume).
    float transmittance(const glm::vec3& p) const {
        const glm::vec3 q = glm::clamp(p * inverse_stride_, glm::vec3(0.0f), max_position_);
        const glm::ivec3 base = glm::min(glm::ivec3(q), max_base_);
        const glm::vec3 f = q - glm::vec3(base);
        const std::size_t n = static_cast<std::size_t>(base.x) + row_ * base.y + slice_ * base.z;
        auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
        const float* t = cells_.data();
        const float c00 = lerp(t[n], t[n + step_.x], f.x);
        const float c10 = lerp(t[n + step_.y], t[n + step_.y + step_.x], f.x);
        const float c01 = lerp(t[n + step_.z], t[n + step_.z + step_.x], f.x);
        const float c11 = lerp(t[n + step_.z + step_.y], t[n + step_.z + step_.y + step_.x], f.x);
        return lerp(lerp(c00, c10, f.y), lerp(c01, c11, f.y), f.z);
    }

    bool empty() const { return cells_.empty(); }
    glm::ivec3 dims() const { return dims_; }
    std::size_t bytes() const { return cells_.size() * sizeof(float); }
    /// Peak bytes while building: the cells plus two slices of extinction.
    std::size_t build_bytes() const { return build_bytes_; }

private:
    std::vector<float> cells_;
    glm::ivec3 dims_{0};
    glm::ivec3 max_base_{0};
    glm::vec3 max_position_{0.0f};
    glm::vec3 inverse_stride_{1.0f};
    glm::ivec3 step_{0};  ///< offsets to the +x, +y, +z neighbours (0 on a one-cell axis)
    std::size_t row_ = 0, slice_ = 0;
    std::size_t build_bytes_ = 0;
};

/// Cells of a light volume over grid_dims with the given stride along each axis.
glm::ivec3 light_volume_dims(glm::ivec3 grid_dims, int stride);

} // namespace volren::cpu
