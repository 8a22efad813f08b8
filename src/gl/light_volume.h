#pragma once
// Internal: glray's light volume for shadows (thesis eq. 3.7), built on the GPU by shaders/light_volume.comp.glsl
// with the CPU LightVolume's sweep (src/cpu/light_volume.h), so that glray's shadows are the CPU's: an R32F 3D
// texture of the transmittance towards a directional light, cells at most `stride` voxels apart, read trilinearly.

#include <cstddef>
#include <optional>
#include <vector>

#include <glad/gl.h>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <volren/core/cut_region.h>
#include <volren/core/table_index.h>

#include <volren/core/gradient_opacity.h>

#include "gl_program.h"
#include "gl_resources.h"

namespace volren::gl {

class LightVolume {
public:
    /// grid_dims and spacing: the volume's; stride: at most this many voxels between light cells (1, 2 or 4);
    /// two_dimensional: the extinction comes from a 2D table over (value, gradient magnitude). Allocates the
    /// texture; builds nothing yet. cut: the scene's index-space half-spaces (cut_region.h): voxels outside them cast
    /// no shadow, as on the CPU.
    /// gradient_opacity: each voxel's opacity is modulated by gradient opacity (set_table's factors).
    LightVolume(const GladGLContext& gl, glm::ivec3 grid_dims, glm::dvec3 spacing, int stride, bool two_dimensional,
                bool gradient_opacity, const std::vector<HalfSpace>& cut);
    ~LightVolume();
    LightVolume(const LightVolume&) = delete;
    LightVolume& operator=(const LightVolume&) = delete;

    /// The unit-distance table the extinction comes from (entries as the raycaster's tables: a 2D one value
    /// fastest), and its index mapping.
    /// factors: gradient opacity's, with gradient_opacity (else null).
    void set_table(const std::vector<glm::vec4>& entries, TableIndex value_index, TableIndex gradient_index,
                   int value_entries, double opacity_unit_distance, const GradientOpacityTable* factors);
    /// Sweeps the volume for a light towards to_light (unit). The volume's value and gradient textures must be bound
    /// on value_unit and gradient_unit; table_unit is used for the table and factor_unit for gradient opacity's
    /// factors. Leaves image unit 0 unbound.
    void build(const glm::dvec3& to_light, GLint value_unit, GLint gradient_unit, GLint table_unit, GLint factor_unit);

    GLuint texture() const { return texture_; }
    /// Voxels between neighbouring light cells along each axis (the CPU's light_cell_spacing).
    glm::dvec3 cell_spacing() const { return cell_spacing_; }
    glm::ivec3 dims() const { return dims_; }
    std::size_t bytes() const { return std::size_t(dims_.x) * std::size_t(dims_.y) * std::size_t(dims_.z) * 4; }

private:
    const GladGLContext& gl_;
    std::optional<Program> program_;
    glm::ivec3 dims_{0};
    glm::dvec3 cell_spacing_{1.0};  ///< voxels between cells
    glm::dvec3 cell_size_{1.0};     ///< world size of a cell interval
    GLuint texture_ = 0, table_buffer_ = 0, table_texture_ = 0;
    BufferTexture factors_;  ///< gradient opacity's factors
};

}  // namespace volren::gl
