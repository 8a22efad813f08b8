// gl3d: one 3D texture cut by view-aligned slice polygons, back to front (Jonsson 2005, section 6.3); with shadows,
// by half-angle slices drawn alternately into the eye buffer and a light buffer (Kniss et al. 2002/2003,
// half_angle.h).

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include <volren/core/error.h>

#include "half_angle.h"
#include "slice_geometry.h"
#include "slicing_renderer.h"

namespace volren::gl {

namespace {

/// The phase that puts the planes dot(direction, x) = k * spacing + phase of the volume's frame on the planes
/// dot(D direction, x_world) = k * spacing of the world: slices anchored in the world, so that the same voxels
/// stored turned or mirrored (a direction matrix) are sliced where the axis-aligned ones are. With
/// x_world = o + D (x - o), the world plane is dot(direction, x) = k * spacing + dot(direction, o) - dot(D direction,
/// o). 0 for an axis-aligned volume.
double world_anchored_phase(const Volume& volume, const glm::dvec3& frame_direction) {
    if (volume.axis_aligned()) return 0.0;
    return glm::dot(frame_direction, volume.origin()) -
           glm::dot(volume.to_world_direction(frame_direction), volume.origin());
}

class ViewSliceRenderer final : public SlicingRenderer {
public:
    ViewSliceRenderer(const Scene& scene, GlContext& context)
        : SlicingRenderer(scene, context, false), shadows_(scene.shadows) {
        const glm::ivec3 dims = volume_->dims();
        const int largest = std::max({dims.x, dims.y, dims.z});
        if (largest > max_3d_texture_)
            throw Error("gl3d: the volume's " + std::to_string(largest) +
                        " voxels along an axis exceed GL_MAX_3D_TEXTURE_SIZE " + std::to_string(max_3d_texture_));
        if (shadows_) {
            // Eq. 3.7's light is the shading's (the CPU's LightVolume takes the same one): a headlight without
            // shading.
            if (scene.shading && !scene.shading->headlight)
                shadow_light_ = scene.shading->in_frame_of(*volume_).light_direction;
            // The light pass classifies as the eye pass does and keeps only the opacity.
            const std::vector<ShaderDefine> light_defines{
                {"CLASSIFY_2D", scene.transfer_function_2d ? 1 : 0},
                {"GRADIENT_OPACITY", scene.gradient_opacity ? 1 : 0},
                {"PREINTEGRATED", classification_ == Classification::preintegrated},
                {"LIGHT_PASS", 1}};
            light_program_.emplace(gl_, "slice.vert.glsl",
                                   std::vector<std::string_view>{"table_index.glsl", "phong.glsl", "opacity.glsl",
                                                                 "preintegration.glsl", "cut.glsl", "slice.frag.glsl"},
                                   light_defines);
            light_target_.emplace(gl_);
            // The CPU light volume's resolution: one light texel per shadows.stride() voxels.
            const glm::dvec3 spacing = volume_->spacing();
            const double diagonal = glm::length(volume_->bounds_max() - volume_->bounds_min());
            light_buffer_size_ = light_buffer_size(0.5 * diagonal, std::min({spacing.x, spacing.y, spacing.z}),
                                                   shadows_->stride(), max_2d_texture_);
        }
        finish_setup();
    }
    ~ViewSliceRenderer() override {
        if (!gl_.DeleteTextures) return;
        for (GLuint texture : {value_texture_, gradient_texture_})
            if (texture) gl_.DeleteTextures(1, &texture);
        light_program_.reset();
        light_target_.reset();
    }

private:
    void upload_volume_textures(const float* values, const std::vector<glm::vec3>& gradients) override {
        const glm::ivec3 dims = volume_->dims();
        gl_.ActiveTexture(GL_TEXTURE0 + value_unit);
        value_texture_ = make_texture(GL_TEXTURE_3D);
        gl_.TexImage3D(GL_TEXTURE_3D, 0, GL_R32F, dims.x, dims.y, dims.z, 0, GL_RED, GL_FLOAT, values);
        if (needs_gradients_) {
            gl_.ActiveTexture(GL_TEXTURE0 + gradient_unit);
            gradient_texture_ = make_texture(GL_TEXTURE_3D);
            gl_.TexImage3D(GL_TEXTURE_3D, 0, GL_RGB32F, dims.x, dims.y, dims.z, 0, GL_RGB, GL_FLOAT, gradients.data());
        }
    }
    void set_sampler_uniforms(const Program& program) const override {
        gl_.Uniform1i(program.uniform("value_texture"), value_unit);
        gl_.Uniform1i(program.uniform("gradient_texture"), gradient_unit);
    }
    int draw(const Camera& camera, const CameraRays& rays, bool& composited_under) override {
        const glm::dvec3 forward = rays.view_direction();
        if (!shadows_) return draw_view_slices(forward);
        // Towards the light: the shading's fixed light, or a headlight at the camera.
        const glm::dvec3 to_light = shadow_light_ ? *shadow_light_ : -forward;
        const HalfAngleSlicing slicing = half_angle_slicing(forward, to_light, step_world_);
        if (camera.projection == Projection::perspective &&
            !slices_sorted_for_eye(volume_->bounds_min(), volume_->bounds_max(), slicing, rays.position()))
            throw Error(
                "gl3d: shadows: the perspective camera is inside or too close beside the volume for "
                "half-angle slicing (its rays would cross the slices in both orders): move it back, use an "
                "orthographic camera or renderer cpu");
        composited_under = slicing.eye_front_to_back;
        if (composited_under) {
            // Front to back starts from nothing; the background goes under the result after read-back.
            gl_.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
            gl_.Clear(GL_COLOR_BUFFER_BIT);
        }
        return draw_half_angle(slicing, to_light);
    }
    void add_frame_stats(GlFrameStats& stats) const override {
        stats.light_buffer_size = shadows_ ? light_buffer_size_ : 0;
    }
    int draw_view_slices(const glm::dvec3& forward);
    /// Shadows: half-angle slices, each drawn into the eye buffer (bound, cleared) and then into the light buffer.
    int draw_half_angle(const HalfAngleSlicing& slicing, const glm::dvec3& to_light);

    std::optional<Shadows> shadows_;
    std::optional<glm::dvec3> shadow_light_;  ///< towards the fixed light; nullopt: a headlight (along the view)
    int light_buffer_size_ = 0;
    GLuint value_texture_ = 0, gradient_texture_ = 0;
    std::optional<Program> light_program_;      ///< shadows: the light pass (opacity only)
    std::optional<RenderTarget> light_target_;  ///< shadows: the light buffer
};

int ViewSliceRenderer::draw_view_slices(const glm::dvec3& forward) {
    // View-aligned slices step_world apart, back to front, each the plane's polygon inside the volume's box.
    const glm::dvec3 lo = volume_->bounds_min(), hi = volume_->bounds_max();
    set_slab_uniforms(forward, step_world_);
    std::vector<glm::vec3> triangles;
    int slices = 0;
    for (double offset : slice_offsets(lo, hi, forward, step_world_, world_anchored_phase(*volume_, forward))) {
        const std::vector<glm::dvec3> polygon = slice_polygon(lo, hi, forward, offset);
        if (polygon.size() < 3) continue;
        ++slices;
        for (std::size_t n = 1; n + 1 < polygon.size(); ++n)
            for (const glm::dvec3& vertex : {polygon[0], polygon[n], polygon[n + 1]})
                triangles.emplace_back(vertex - centre_);
    }
    gl_.ActiveTexture(GL_TEXTURE0 + value_unit);
    gl_.BindTexture(GL_TEXTURE_3D, value_texture_);
    gl_.ActiveTexture(GL_TEXTURE0 + gradient_unit);
    gl_.BindTexture(GL_TEXTURE_3D, gradient_texture_);
    draw_triangles(triangles);
    return slices;
}

int ViewSliceRenderer::draw_half_angle(const HalfAngleSlicing& slicing, const glm::dvec3& to_light) {
    // Slice polygons nearest the light first, each slice's triangles a range of one vertex buffer.
    const glm::dvec3 lo = volume_->bounds_min(), hi = volume_->bounds_max();
    std::vector<glm::vec3> triangles;
    std::vector<std::pair<GLint, GLsizei>> ranges;
    for (double offset : half_angle_offsets(lo, hi, slicing, world_anchored_phase(*volume_, -slicing.normal))) {
        const std::vector<glm::dvec3> polygon = slice_polygon(lo, hi, -slicing.normal, offset);
        if (polygon.size() < 3) continue;
        const GLint first = GLint(triangles.size());
        for (std::size_t n = 1; n + 1 < polygon.size(); ++n)
            for (const glm::dvec3& vertex : {polygon[0], polygon[n], polygon[n + 1]})
                triangles.emplace_back(vertex - centre_);
        ranges.emplace_back(first, GLsizei(triangles.size()) - first);
    }
    gl_.ActiveTexture(GL_TEXTURE0 + value_unit);
    gl_.BindTexture(GL_TEXTURE_3D, value_texture_);
    gl_.ActiveTexture(GL_TEXTURE0 + gradient_unit);
    gl_.BindTexture(GL_TEXTURE_3D, gradient_texture_);
    gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(triangles.size() * sizeof(glm::vec3)), triangles.data(), GL_STREAM_DRAW);

    // The light buffer: an orthographic view along the light of the volume's bounding sphere, cleared to
    // transmittance 1. RGBA32F because it multiplies by (1 - alpha) once per slice, hundreds of times: a 16-bit
    // float rounds each product by up to 2^-11 relative, which for the faint slabs of a translucent medium (alpha
    // around 1e-3) is a large fraction of the attenuation itself. 32-bit float is colour-renderable, blendable and
    // filterable in GL 3.3 core (as on this 4.5 context and llvmpipe).
    const double radius = 0.5 * glm::length(hi - lo) + 1e-6;
    const glm::mat4 light_projection(light_view_projection(to_light, radius));
    gl_.UseProgram(program_->id());
    gl_.UniformMatrix4fv(program_->uniform("light_view_projection"), 1, GL_FALSE, &light_projection[0][0]);
    gl_.Uniform1i(program_->uniform("light_buffer"), light_buffer_unit);
    set_volume_uniforms(*light_program_, light_projection, -to_light);
    light_target_->bind(light_buffer_size_, light_buffer_size_, GlOptions::Framebuffer::rgba32f, scratch_unit);
    gl_.ClearColor(1.0f, 1.0f, 1.0f, 1.0f);
    gl_.Clear(GL_COLOR_BUFFER_BIT);
    gl_.ActiveTexture(GL_TEXTURE0 + light_buffer_unit);
    gl_.BindTexture(GL_TEXTURE_2D, light_target_->colour_texture());
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);

    // Per slice (Kniss et al. 2002, section 5): the eye pass reads the light buffer (the slices before it), then
    // the light pass multiplies the slice's (1 - alpha) into it. The light pass's program has no light_buffer
    // sampler, so the buffer it draws into is never read while it is drawn (no feedback loop).
    for (const auto& [first, count] : ranges) {
        target_->rebind();
        gl_.UseProgram(program_->id());
        // "Under" front to back (Porter & Duff 1984): C += (1 - A) c, A += (1 - A) a; "over" back to front.
        if (slicing.eye_front_to_back) gl_.BlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE);
        else gl_.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        gl_.DrawArrays(GL_TRIANGLES, first, count);
        light_target_->rebind();
        gl_.UseProgram(light_program_->id());
        gl_.BlendFunc(GL_ZERO, GL_ONE_MINUS_SRC_ALPHA);
        gl_.DrawArrays(GL_TRIANGLES, first, count);
    }
    target_->rebind();
    return int(ranges.size());
}

}  // namespace

std::unique_ptr<GlRendererState> make_view_slice_renderer(const Scene& scene, GlContext& context) {
    return std::make_unique<ViewSliceRenderer>(scene, context);
}

}  // namespace volren::gl
