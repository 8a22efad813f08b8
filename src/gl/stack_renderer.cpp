// gl2d: three stacks of axis-aligned 2D slices, the stack most facing the view drawn back to front (Jonsson 2005,
// section 6.2; the thesis's 2D-texture pipeline: post-classification of one scalar per slice).

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <volren/core/error.h>

#include "slicing_renderer.h"

namespace volren::gl {

namespace {

class StackRenderer final : public SlicingRenderer {
public:
    StackRenderer(const Scene& scene, GlContext& context) : SlicingRenderer(scene, context, true) {
        const glm::ivec3 dims = volume_->dims();
        const int largest = std::max({dims.x, dims.y, dims.z});
        if (largest > max_2d_texture_ || largest > max_layers_)
            throw Error("gl2d: the volume's " + std::to_string(largest) +
                        " voxels along an axis exceed GL_MAX_TEXTURE_SIZE " + std::to_string(max_2d_texture_) +
                        " or GL_MAX_ARRAY_TEXTURE_LAYERS " + std::to_string(max_layers_));
        finish_setup();
    }
    ~StackRenderer() override {
        if (!gl_.DeleteTextures) return;
        for (GLuint texture : {value_layers_[0], value_layers_[1], value_layers_[2], gradient_layers_[0],
                               gradient_layers_[1], gradient_layers_[2]})
            if (texture) gl_.DeleteTextures(1, &texture);
    }

private:
    void upload_volume_textures(const float* values, const std::vector<glm::vec3>& gradients) override {
        const glm::ivec3 dims = volume_->dims();
        // Three stacks: for axis a, layers along a, each layer an image over the other two axes (plane_axes).
        for (int axis = 0; axis < 3; ++axis) {
            const int u_axis = axis == 0 ? 1 : 0, v_axis = axis == 2 ? 1 : 2;
            const int width = dims[u_axis], height = dims[v_axis], layers = dims[axis];
            std::vector<float> layer_values(volume_->voxel_count());
            std::vector<glm::vec3> layer_gradients(needs_gradients_ ? volume_->voxel_count() : 0);
            for (int layer = 0; layer < layers; ++layer)
                for (int v = 0; v < height; ++v)
                    for (int u = 0; u < width; ++u) {
                        glm::ivec3 voxel;
                        voxel[axis] = layer;
                        voxel[u_axis] = u;
                        voxel[v_axis] = v;
                        const std::size_t source = volume_->index(voxel.x, voxel.y, voxel.z);
                        const std::size_t target =
                            static_cast<std::size_t>(u) +
                            static_cast<std::size_t>(width) *
                                (static_cast<std::size_t>(v) + static_cast<std::size_t>(height) * layer);
                        layer_values[target] = values[source];
                        if (needs_gradients_) layer_gradients[target] = gradients[source];
                    }
            gl_.ActiveTexture(GL_TEXTURE0 + value_unit);
            value_layers_[axis] = make_texture(GL_TEXTURE_2D_ARRAY);
            gl_.TexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_R32F, width, height, layers, 0, GL_RED, GL_FLOAT,
                           layer_values.data());
            if (needs_gradients_) {
                gl_.ActiveTexture(GL_TEXTURE0 + gradient_unit);
                gradient_layers_[axis] = make_texture(GL_TEXTURE_2D_ARRAY);
                gl_.TexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGB32F, width, height, layers, 0, GL_RGB, GL_FLOAT,
                               layer_gradients.data());
            }
        }
    }
    void set_sampler_uniforms(const Program& program) const override {
        gl_.Uniform1i(program.uniform("value_layers"), value_unit);
        gl_.Uniform1i(program.uniform("gradient_layers"), gradient_unit);
    }
    int draw(const Camera&, const CameraRays& rays, bool&) override { return draw_slices(rays.view_direction()); }
    int draw_slices(const glm::dvec3& forward);

    GLuint value_layers_[3] = {0, 0, 0}, gradient_layers_[3] = {0, 0, 0};  // one stack per axis
};

int StackRenderer::draw_slices(const glm::dvec3& forward) {
    // The stack most facing the view: the axis with the largest |forward| component (switching at 45 degrees).
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(forward[a]) > std::abs(forward[axis])) axis = a;
    const int u_axis = axis == 0 ? 1 : 0, v_axis = axis == 2 ? 1 : 2;
    const glm::ivec3 dims = volume_->dims();
    const glm::dvec3 lo = volume_->bounds_min(), hi = volume_->bounds_max();
    const double spacing = volume_->spacing()[axis];
    // With interpolated slices, intermediate slices between voxel layers at about sampling.step apart.
    const int per_gap = options_.interpolate_slices ? std::max(1, int(std::lround(spacing / step_world_))) : 1;
    const int slice_count = (dims[axis] - 1) * per_gap + 1;
    // Opacity for the distance between slices along the stack's axis; each fragment lengthens it to its own ray's
    // distance between the slices, (spacing / per_gap) / |cos| (slice.frag.glsl, slab_path).
    const double slab_spacing = spacing / per_gap;
    glm::dvec3 normal(0.0);
    normal[axis] = 1.0;
    set_slab_uniforms(normal, slab_spacing);
    upload_table_1d(tables_->table_1d_for_step(slab_spacing));

    std::vector<glm::vec3> triangles;
    triangles.reserve(std::size_t(slice_count) * 6);
    for (int s = 0; s < slice_count; ++s) {
        // Back to front: looking along +axis, the far slices have the largest index.
        const int slice = forward[axis] > 0 ? slice_count - 1 - s : s;
        const double position = lo[axis] + spacing * double(slice) / per_gap;
        glm::dvec3 corner[4];
        for (int c = 0; c < 4; ++c) {
            corner[c][axis] = position;
            corner[c][u_axis] = (c == 1 || c == 2) ? hi[u_axis] : lo[u_axis];
            corner[c][v_axis] = (c >= 2) ? hi[v_axis] : lo[v_axis];
        }
        for (int index : {0, 1, 2, 0, 2, 3})
            triangles.emplace_back(corner[index] - centre_);
    }
    gl_.Uniform1i(program_->uniform("stack_axis"), axis);
    gl_.Uniform2i(program_->uniform("plane_axes"), u_axis, v_axis);
    gl_.Uniform1i(program_->uniform("layer_count"), dims[axis]);
    gl_.ActiveTexture(GL_TEXTURE0 + value_unit);
    gl_.BindTexture(GL_TEXTURE_2D_ARRAY, value_layers_[axis]);
    gl_.ActiveTexture(GL_TEXTURE0 + gradient_unit);
    gl_.BindTexture(GL_TEXTURE_2D_ARRAY, gradient_layers_[axis]);
    draw_triangles(triangles);
    return slice_count;
}

}  // namespace

std::unique_ptr<GlRendererState> make_stack_renderer(const Scene& scene, GlContext& context) {
    return std::make_unique<StackRenderer>(scene, context);
}

}  // namespace volren::gl
