#pragma once
// Internal: what the two slicing renderers of GlRenderer share (Jonsson 2005, ch. 6-7): the scene's tables uploaded
// (ClassificationTables), the shader program of slice.frag.glsl, the render target, the per-frame set-up (view,
// uniforms, blending) and the read-back (MIP's classification, the background under a front-to-back result).
// gl2d (stack_renderer.cpp: three stacks of axis-aligned 2D textures) and gl3d (view_slice_renderer.cpp: one 3D
// texture cut by view-aligned or half-angle slices) add their volume textures and their slices.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glad/gl.h>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <volren/core/camera.h>
#include <volren/core/classification_tables.h>
#include <volren/core/render_plan.h>
#include <volren/core/scene.h>

#include "gl_program.h"
#include "gl_resources.h"
#include "preintegration_buffers.h"
#include "renderer_state.h"

namespace volren::gl {

// Texture units, fixed per sampler.
enum SliceUnit : GLint {
    value_unit = 0,
    gradient_unit = 1,
    transfer_1d_unit = 2,
    transfer_2d_unit = 3,
    preintegration_integrals_unit = 4,   ///< pre-integrated: the antiderivatives (preintegration.glsl)
    light_buffer_unit = 5,               ///< gl3d shadows: the light buffer's transmittance
    preintegration_correction_unit = 6,  ///< pre-integrated: the self-attenuation corrections
    scratch_unit = 7,           ///< for binding textures while creating them, so no sampler's binding is disturbed
    gradient_opacity_unit = 8,  ///< gradient opacity: its factors (GradientOpacityTable)
};

class SlicingRenderer : public GlRendererState {
public:
    ~SlicingRenderer() override;
    Image render(const Camera& camera, const ImageSettings& settings, RenderStats* stats) override;
    void set_transfer_functions(const TransferFunction1D& function,
                                const std::optional<TransferFunction2D>& function_2d,
                                const std::optional<GradientOpacity>& gradient_opacity) override;
    const RenderPlan& plan() const override { return plan_; }
    double setup_seconds() const override { return upload_seconds_; }

protected:
    /// The checks, the plan, the program (its #defines from the plan); stack_2d: gl2d's variant. The derived
    /// renderer then checks its texture limits and calls finish_setup().
    SlicingRenderer(const Scene& scene, GlContext& context, bool stack_2d);
    /// Uploads the volume (upload_volume_textures) and the tables, makes the vertex buffer; times it all.
    void finish_setup();

    /// The volume as the derived renderer's textures: values (float, NaN kept) and, when given, gradients.
    virtual void upload_volume_textures(const float* values, const std::vector<glm::vec3>& gradients) = 0;
    /// Binds the program's value and gradient samplers to their units.
    virtual void set_sampler_uniforms(const Program& program) const = 0;
    /// Draws the frame's slices into the bound target; sets composited_under when they went front to back (the
    /// background then goes under the result after read-back). Returns the slices drawn.
    virtual int draw(const Camera& camera, const CameraRays& rays, bool& composited_under) = 0;
    /// What render() adds to the frame's GL figures (gl3d: its light buffer).
    virtual void add_frame_stats(GlFrameStats&) const {}

    void check(const char* what) const { check_error(gl_, what); }
    GLuint make_texture(GLenum target) {
        return gl::make_texture(gl_, target, filter_ == Filter::nearest ? GL_NEAREST : GL_LINEAR);
    }
    /// The uniforms every program of the renderer reads: the transform, the volume's texture mapping, and the offset
    /// from a slab's front to its back along back_direction (the view for the eye, the light's travel for the light
    /// pass).
    void set_volume_uniforms(const Program& program, const glm::mat4& view_projection,
                             const glm::dvec3& back_direction);
    /// Slices spacing world units apart along the unit normal, their table's opacity made for that spacing.
    void set_slab_uniforms(const glm::dvec3& normal, double spacing) const {
        gl_.Uniform3f(program_->uniform("slab_normal"), float(normal.x), float(normal.y), float(normal.z));
        gl_.Uniform1f(program_->uniform("slab_spacing"), float(spacing));
        gl_.Uniform1f(program_->uniform("table_step"), float(spacing));
    }
    /// Fills the 1D table's buffer texture on transfer_1d_unit (created on first use). A buffer texture
    /// (GL_MAX_TEXTURE_BUFFER_SIZE is at least 65536 = the largest recommended size), not a 1D texture, whose
    /// GL_MAX_TEXTURE_SIZE (16384 on llvmpipe) once capped the table silently below the CPU's 65536 entries.
    void upload_table_1d(const ClassificationTable& table);
    /// Draws triangles (in the volume frame, relative to centre_) from the vertex buffer.
    void draw_triangles(const std::vector<glm::vec3>& triangles);

    GlContext& context_;
    GladGLContext gl_{};
    Scene scene_;  ///< as rendered: its transfer functions the latest set
    RenderPlan plan_;
    std::optional<ClassificationTables> tables_;  ///< the shared tables (classification_tables.h), uploaded
    Classification classification_;
    Optics optics_;
    std::string variant_;  ///< the shader's defines, as --stats lists them
    std::optional<PhongShading> shading_;
    Filter filter_;
    GlOptions options_;
    std::shared_ptr<const Volume> volume_;
    VolumeStatistics statistics_;
    glm::dvec3 centre_{0.0};
    double step_world_ = 0.0;
    float max_gradient_magnitude_ = 0.0f;
    bool needs_gradients_ = false;
    BufferTexture gradient_opacity_;   ///< gradient opacity's factors, on gradient_opacity_unit
    bool table_1d_per_frame_ = false;  ///< gl2d: the 1D table is made per frame, for its stack's spacing
    std::optional<Program> program_;
    std::optional<RenderTarget> target_;
    std::string gl_renderer_, gl_version_;
    GLint max_3d_texture_ = 0, max_2d_texture_ = 0, max_layers_ = 0;

private:
    void upload_tables();
    void bind_common(const Camera& camera, const CameraRays& rays, const ImageSettings& settings);
    /// MIP: turns the framebuffer's maxima (1 + normalised value, 0 where nothing was drawn) into pixels.
    void classify_maxima(std::vector<glm::vec4>& pixels, const glm::dvec3& background) const;

    BufferTexture transfer_1d_;
    GLuint transfer_2d_ = 0;
    std::optional<PreintegrationBuffers> preintegration_;  ///< pre-integrated: what preintegration.glsl reads
    GLuint vertex_array_ = 0, vertex_buffer_ = 0;
    double upload_seconds_ = 0.0;
};

/// gl2d (stack_renderer.cpp).
std::unique_ptr<GlRendererState> make_stack_renderer(const Scene& scene, GlContext& context);
/// gl3d (view_slice_renderer.cpp).
std::unique_ptr<GlRendererState> make_view_slice_renderer(const Scene& scene, GlContext& context);

}  // namespace volren::gl
