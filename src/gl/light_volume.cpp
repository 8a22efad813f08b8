#include "light_volume.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "gl_resources.h"

namespace volren::gl {

LightVolume::LightVolume(const GladGLContext& gl, glm::ivec3 grid_dims, glm::dvec3 spacing, int stride,
                         bool two_dimensional, bool gradient_opacity, const std::vector<HalfSpace>& cut)
    : gl_(gl) {
    program_.emplace(
        gl_, std::vector<std::string_view>{"table_index.glsl", "opacity.glsl", "cut.glsl", "light_volume.comp.glsl"},
        std::vector<ShaderDefine>{{"CLASSIFY_2D", two_dimensional ? 1 : 0},
                                  {"GRADIENT_OPACITY", gradient_opacity ? 1 : 0}});
    gl_.UseProgram(program_->id());
    set_cut_uniforms(gl_, *program_, cut);
    // The CPU's light_volume_dims and light_cell_spacing (src/cpu/light_volume.h): at most `stride` voxels between
    // cells, spaced evenly from face to face.
    for (int axis = 0; axis < 3; ++axis) {
        dims_[axis] = (grid_dims[axis] - 1 + stride - 1) / stride + 1;
        cell_spacing_[axis] = dims_[axis] > 1 ? double(grid_dims[axis] - 1) / (dims_[axis] - 1) : 1.0;
    }
    cell_size_ = spacing * cell_spacing_;
    gl_.GenTextures(1, &texture_);
    gl_.BindTexture(GL_TEXTURE_3D, texture_);
    gl_.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);  // trilinear, as the CPU reads it
    gl_.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        gl_.TexParameteri(GL_TEXTURE_3D, wrap, GL_CLAMP_TO_EDGE);
    gl_.TexStorage3D(GL_TEXTURE_3D, 1, GL_R32F, dims_.x, dims_.y, dims_.z);
}

LightVolume::~LightVolume() {
    if (!gl_.DeleteTextures) return;
    for (GLuint texture : {texture_, table_texture_})
        if (texture) gl_.DeleteTextures(1, &texture);
    if (table_buffer_) gl_.DeleteBuffers(1, &table_buffer_);
    delete_buffer_texture(gl_, factors_);
}

void LightVolume::set_table(const std::vector<glm::vec4>& entries, TableIndex value_index, TableIndex gradient_index,
                            int value_entries, double opacity_unit_distance, const GradientOpacityTable* factors) {
    if (!table_buffer_) gl_.GenBuffers(1, &table_buffer_);
    gl_.BindBuffer(GL_TEXTURE_BUFFER, table_buffer_);
    gl_.BufferData(GL_TEXTURE_BUFFER, GLsizeiptr(entries.size() * sizeof(glm::vec4)), entries.data(), GL_STATIC_DRAW);
    if (!table_texture_) gl_.GenTextures(1, &table_texture_);
    gl_.BindTexture(GL_TEXTURE_BUFFER, table_texture_);
    gl_.TexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, table_buffer_);
    const GLuint id = program_->id();
    gl_.UseProgram(id);
    gl_.Uniform3f(program_->uniform("value_index"), value_index.minimum, value_index.scale, value_index.last);
    gl_.Uniform3f(program_->uniform("gradient_index"), gradient_index.minimum, gradient_index.scale,
                  gradient_index.last);
    gl_.Uniform1i(program_->uniform("value_entries"), value_entries);
    gl_.Uniform1f(program_->uniform("inverse_unit"), static_cast<float>(1.0 / opacity_unit_distance));
    if (factors) {
        const TableIndex index = factors->index_mapping();
        gl_.Uniform3f(program_->uniform("gradient_opacity_index"), index.minimum, index.scale, index.last);
        // Filled on the scratch binding of whichever unit is active; build() binds it on its own unit.
        GLint active = 0;
        gl_.GetIntegerv(GL_ACTIVE_TEXTURE, &active);
        fill_buffer_texture(gl_, factors_, GL_R32F, factors->entries().data(), factors->size() * sizeof(float),
                            active - GL_TEXTURE0);
    }
}

void LightVolume::build(const glm::dvec3& to_light, GLint value_unit, GLint gradient_unit, GLint table_unit,
                        GLint factor_unit) {
    // The sweep geometry of the CPU's LightVolume::prepare: along the largest component of the light direction in
    // light-cell units; one slice towards the light is the offset (du, dv) within the slice.
    const glm::dvec3 direction = to_light / cell_size_;
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(direction[a]) > std::abs(direction[axis])) axis = a;
    const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;
    const glm::dvec3 one_slice = direction / std::abs(direction[axis]);
    const int towards_light = direction[axis] > 0.0 ? 1 : -1;
    const GLuint id = program_->id();
    gl_.UseProgram(id);
    gl_.Uniform1i(program_->uniform("value_texture"), value_unit);
    gl_.Uniform1i(program_->uniform("gradient_texture"), gradient_unit);
    gl_.Uniform1i(program_->uniform("base_table"), table_unit);
    gl_.Uniform3f(program_->uniform("cell_spacing"), float(cell_spacing_.x), float(cell_spacing_.y),
                  float(cell_spacing_.z));
    gl_.Uniform3i(program_->uniform("axes"), axis, u_axis, v_axis);
    gl_.Uniform2f(program_->uniform("offset"), float(one_slice[u_axis]), float(one_slice[v_axis]));
    gl_.Uniform1f(program_->uniform("step_world"), float(glm::length(one_slice * cell_size_)));
    gl_.ActiveTexture(GL_TEXTURE0 + table_unit);
    gl_.BindTexture(GL_TEXTURE_BUFFER, table_texture_);
    if (factors_.texture) {
        gl_.Uniform1i(program_->uniform("gradient_opacity_table"), factor_unit);
        gl_.ActiveTexture(GL_TEXTURE0 + factor_unit);
        gl_.BindTexture(GL_TEXTURE_BUFFER, factors_.texture);
    }
    // The slice facing the light lets it in unattenuated; then each slice from the one before it.
    const float one = 1.0f;
    gl_.ClearTexImage(texture_, 0, GL_RED, GL_FLOAT, &one);
    gl_.BindImageTexture(0, texture_, 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32F);
    const GLuint groups_u = GLuint(dims_[u_axis] + 7) / 8, groups_v = GLuint(dims_[v_axis] + 7) / 8;
    const int slices = dims_[axis];
    int s = towards_light > 0 ? slices - 1 : 0;
    for (int n = 1; n < slices; ++n) {
        const int previous = s;
        s -= towards_light;
        gl_.MemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);  // the previous slice's stores before its loads
        gl_.Uniform1i(program_->uniform("slice"), s);
        gl_.Uniform1i(program_->uniform("previous_slice"), previous);
        gl_.DispatchCompute(groups_u, groups_v, 1);
    }
    gl_.MemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
    gl_.BindImageTexture(0, 0, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32F);
    check_error(gl_, "sweeping the light volume");
}

}  // namespace volren::gl
