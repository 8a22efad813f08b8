#include <volren/gl/renderer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <glad/gl.h>
#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include <volren/core/classification_table.h>
#include <volren/core/classification_tables.h>
#include <volren/core/error.h>
#include <volren/core/gradient.h>
#include <volren/core/preintegration_table.h>
#include <volren/core/ray_sampling.h>
#include <volren/core/render_plan.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/core/transfer_function_2d.h>

#include "gl_program.h"
#include "gl_resources.h"
#include "half_angle.h"
#include "preintegration_buffers.h"
#include "renderer_state.h"
#include "slice_geometry.h"

namespace volren {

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

// Texture units, fixed per sampler.
enum Unit : GLint {
    value_unit = 0,
    gradient_unit = 1,
    transfer_1d_unit = 2,
    transfer_2d_unit = 3,
    preintegration_integrals_unit = 4,   ///< pre-integrated: the antiderivatives (preintegration.glsl)
    light_buffer_unit = 5,               ///< gl3d shadows: the light buffer's transmittance
    preintegration_correction_unit = 6,  ///< pre-integrated: the self-attenuation corrections
    scratch_unit = 7,  ///< for binding textures while creating them, so no sampler's binding is disturbed
};

}  // namespace

class SlicingRenderer final : public GlRendererState {
public:
    SlicingRenderer(const Scene& scene, GlContext& context);
    ~SlicingRenderer() override;
    Image render(const Camera& camera, const ImageSettings& settings, RenderStats* stats) override;
    const RenderPlan& plan() const override { return plan_; }
    double setup_seconds() const override { return upload_seconds_; }

private:
    void check(const char* what) const { gl::check_error(gl_, what); }
    GLuint make_texture(GLenum target) {
        return gl::make_texture(gl_, target, filter_ == Filter::nearest ? GL_NEAREST : GL_LINEAR);
    }
    void upload_volume();
    void upload_tables();
    void set_transfer_functions(const TransferFunction1D& function,
                                const std::optional<TransferFunction2D>& function_2d) override {
        context_.make_current();
        function_1d_ = function;
        function_2d_ = function_2d;
        Scene edited = scene_;
        edited.transfer_function = function;
        edited.transfer_function_2d = function_2d;
        plan_ = make_render_plan(edited);
        scene_ = std::move(edited);
        tables_->set_transfer_functions(function, function_2d);
        gl::delete_buffer_texture(gl_, transfer_1d_);
        if (transfer_2d_) {
            gl_.DeleteTextures(1, &transfer_2d_);
            transfer_2d_ = 0;
        }
        upload_tables();
        check("uploading the transfer function");
    }
    void bind_common(const Camera& camera, const CameraRays& rays, const ImageSettings& settings);
    /// The uniforms both of gl3d's programs read: the transform, the volume's texture mapping, and the offset from a
    /// slab's front to its back along back_direction (the view for the eye, the light's travel for the light pass).
    void set_volume_uniforms(const gl::Program& program, const glm::mat4& view_projection,
                             const glm::dvec3& back_direction);
    /// Slices spacing world units apart along the unit normal, their table's opacity made for that spacing.
    void set_slab_uniforms(const glm::dvec3& normal, double spacing) const {
        gl_.Uniform3f(program_->uniform("slab_normal"), float(normal.x), float(normal.y), float(normal.z));
        gl_.Uniform1f(program_->uniform("slab_spacing"), float(spacing));
        gl_.Uniform1f(program_->uniform("table_step"), float(spacing));
    }
    int draw_3d(const glm::dvec3& forward);
    /// Shadows: half-angle slices, each drawn into the eye buffer (bound, cleared) and then into the light buffer.
    int draw_half_angle(const gl::HalfAngleSlicing& slicing, const glm::dvec3& to_light);
    int draw_2d(const glm::dvec3& forward);
    /// MIP: turns the framebuffer's maxima (1 + normalised value, 0 where nothing was drawn) into pixels.
    void classify_maxima(std::vector<glm::vec4>& pixels, const glm::dvec3& background) const;
    /// Fills the 1D table's buffer texture on transfer_1d_unit (created on first use). A buffer texture
    /// (GL_MAX_TEXTURE_BUFFER_SIZE is at least 65536 = the largest recommended size), not a 1D texture, whose
    /// GL_MAX_TEXTURE_SIZE (16384 on llvmpipe) once capped the table silently below the CPU's 65536 entries.
    void upload_table_1d(const ClassificationTable& table);

    GlContext& context_;
    GladGLContext gl_{};
    Scene scene_;  ///< as rendered: its transfer functions the latest set
    RenderPlan plan_;
    std::optional<ClassificationTables> tables_;  ///< the shared tables (classification_tables.h), uploaded
    bool stack_2d_;
    Classification classification_;
    Optics optics_;
    std::string variant_;  ///< the shader's defines, as --stats lists them
    std::optional<PhongShading> shading_;
    GradientOperator gradient_operator_;
    Filter filter_;
    GlOptions options_;
    TransferFunction1D function_1d_;
    std::optional<TransferFunction2D> function_2d_;
    std::size_t preintegration_resolution_;
    std::shared_ptr<const Volume> volume_;
    VolumeStatistics statistics_;
    glm::dvec3 centre_{0.0};
    double step_world_ = 0.0;
    float max_gradient_magnitude_ = 0.0f;
    bool needs_gradients_ = false;
    std::optional<Shadows> shadows_;
    std::optional<glm::dvec3> shadow_light_;  ///< towards the fixed light; nullopt: a headlight (along the view)
    int light_buffer_size_ = 0;

    std::optional<gl::Program> program_;
    GLuint value_texture_ = 0, gradient_texture_ = 0;                      // gl3d
    GLuint value_layers_[3] = {0, 0, 0}, gradient_layers_[3] = {0, 0, 0};  // gl2d: one stack per axis
    gl::BufferTexture transfer_1d_;
    GLuint transfer_2d_ = 0;
    std::optional<gl::PreintegrationBuffers> preintegration_;  ///< pre-integrated: what preintegration.glsl reads
    GLuint vertex_array_ = 0, vertex_buffer_ = 0;
    std::optional<gl::RenderTarget> target_;
    std::optional<gl::Program> light_program_;      ///< shadows: the light pass (opacity only)
    std::optional<gl::RenderTarget> light_target_;  ///< shadows: the light buffer
    double upload_seconds_ = 0.0;
    std::string gl_renderer_, gl_version_;
};

SlicingRenderer::SlicingRenderer(const Scene& scene, GlContext& context)
    : context_(context),
      scene_(scene),
      stack_2d_(scene.renderer == RendererKind::gl2d),
      classification_(scene.classification),
      optics_(scene.optics),
      // Shaded in the volume's frame, where the rays march (PhongShading::in_frame_of).
      shading_(scene.shading && scene.volume ? std::optional(scene.shading->in_frame_of(*scene.volume))
                                             : scene.shading),
      gradient_operator_(scene.gradient),
      filter_(scene.filter),
      options_(scene.gl),
      function_1d_(scene.transfer_function),
      function_2d_(scene.transfer_function_2d),
      preintegration_resolution_(scene.preintegration.resolution),
      volume_(scene.volume),
      shadows_(scene.shadows) {
    const std::string name(to_string(scene.renderer));
    if (scene.renderer != RendererKind::gl2d && scene.renderer != RendererKind::gl3d)
        throw Error("gl: renderer '" + name + "' is not a slicing renderer");
    if (!volume_) throw Error(name + ": the scene's volume is not loaded");
    require_supported(scene, scene.renderer);  // scenes built in code skip the parser, which checks it

    gl_ = gl::load_functions(context_, name);
    target_.emplace(gl_);
    gl_renderer_ = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
    gl_version_ = reinterpret_cast<const char*>(gl_.GetString(GL_VERSION));

    const glm::ivec3 dims = volume_->dims();
    GLint max_3d = 0, max_2d = 0, max_layers = 0;
    gl_.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max_3d);
    gl_.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_2d);
    gl_.GetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
    const int largest = std::max({dims.x, dims.y, dims.z});
    if (!stack_2d_ && largest > max_3d)
        throw Error("gl3d: the volume's " + std::to_string(largest) +
                    " voxels along an axis exceed GL_MAX_3D_TEXTURE_SIZE " + std::to_string(max_3d));
    if (stack_2d_ && (largest > max_2d || largest > max_layers))
        throw Error("gl2d: the volume's " + std::to_string(largest) +
                    " voxels along an axis exceed GL_MAX_TEXTURE_SIZE " + std::to_string(max_2d) +
                    " or GL_MAX_ARRAY_TEXTURE_LAYERS " + std::to_string(max_layers));

    statistics_ = volume_->statistics();
    centre_ = 0.5 * (volume_->bounds_min() + volume_->bounds_max());
    const glm::dvec3 spacing = volume_->spacing();
    // require_supported bounded the slices a step gives (renderer_capabilities.cpp, unsupported_step).
    step_world_ = checked_step_world(*volume_, scene.sampling.step);
    const double diagonal = glm::length(volume_->bounds_max() - volume_->bounds_min());
    // The render plan decides what the shader holds: no lighting (and no gradient texture) where the optical model
    // has no emission or the scene is unshaded, gradients only for lighting or a 2D transfer function.
    plan_ = make_render_plan(scene);
    if (!plan_.shading) shading_.reset();
    needs_gradients_ = plan_.gradients;
    // Eq. 3.7's light is the shading's (the CPU's LightVolume takes the same one): a headlight without shading.
    if (shadows_ && scene.shading && !scene.shading->headlight)
        shadow_light_ = scene.shading->in_frame_of(*volume_).light_direction;

    // The shader variant holds only the code the scene needs (the render plan's stages, as #defines).
    const std::vector<gl::ShaderDefine> defines{{"STACK_2D", stack_2d_ ? 1 : 0},
                                                {"CLASSIFY_2D", function_2d_ ? 1 : 0},
                                                {"PREINTEGRATED", classification_ == Classification::preintegrated},
                                                {"SHADING", shading_ ? 1 : 0},
                                                {"ABSORPTION", optics_ == Optics::absorption},
                                                {"EMISSION", optics_ == Optics::emission},
                                                {"MAXIMUM_INTENSITY", optics_ == Optics::maximum_intensity},
                                                {"SHADOWS", shadows_ ? 1 : 0}};
    for (const gl::ShaderDefine& define : defines)
        if (define.value) variant_ += (variant_.empty() ? "" : " ") + define.name;
    if (variant_.empty()) variant_ = "base";
    program_.emplace(
        gl_, "slice.vert.glsl",
        std::vector<std::string_view>{"phong.glsl", "opacity.glsl", "preintegration.glsl", "slice.frag.glsl"}, defines);
    if (shadows_) {
        // The light pass classifies as the eye pass does and keeps only the opacity.
        const std::vector<gl::ShaderDefine> light_defines{
            {"CLASSIFY_2D", function_2d_ ? 1 : 0},
            {"PREINTEGRATED", classification_ == Classification::preintegrated},
            {"LIGHT_PASS", 1}};
        light_program_.emplace(
            gl_, "slice.vert.glsl",
            std::vector<std::string_view>{"phong.glsl", "opacity.glsl", "preintegration.glsl", "slice.frag.glsl"},
            light_defines);
        light_target_.emplace(gl_);
        // The CPU light volume's resolution: one light texel per shadows.stride() voxels.
        light_buffer_size_ = gl::light_buffer_size(0.5 * diagonal, std::min({spacing.x, spacing.y, spacing.z}),
                                                   shadows_->stride(), max_2d);
    }
    const auto start = Clock::now();
    upload_volume();
    upload_tables();
    gl_.GenVertexArrays(1, &vertex_array_);
    gl_.GenBuffers(1, &vertex_buffer_);
    gl_.BindVertexArray(vertex_array_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, vertex_buffer_);
    gl_.EnableVertexAttribArray(0);
    gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    gl_.Finish();
    check("uploading the volume");
    upload_seconds_ = seconds_since(start);
}

SlicingRenderer::~SlicingRenderer() {
    if (!gl_.DeleteTextures) return;
    GLuint textures[] = {value_texture_,      gradient_texture_,   value_layers_[0],
                         value_layers_[1],    value_layers_[2],    gradient_layers_[0],
                         gradient_layers_[1], gradient_layers_[2], transfer_2d_};
    for (GLuint texture : textures)
        if (texture) gl_.DeleteTextures(1, &texture);
    if (vertex_buffer_) gl_.DeleteBuffers(1, &vertex_buffer_);
    gl::delete_buffer_texture(gl_, transfer_1d_);
    if (vertex_array_) gl_.DeleteVertexArrays(1, &vertex_array_);
    preintegration_.reset();
    program_.reset();
    light_program_.reset();
    target_.reset();
    light_target_.reset();
}

void SlicingRenderer::upload_volume() {
    const glm::ivec3 dims = volume_->dims();
    // Values as 32-bit float (NaN kept, so the shader sees it), gradients as float RGB in world units.
    const std::vector<float> values = gl::float_values(*volume_);
    std::vector<glm::vec3> gradients;
    if (needs_gradients_) {
        gradients = compute_gradients(*volume_, gradient_operator_);
        for (const glm::vec3& g : gradients)
            max_gradient_magnitude_ = std::max(max_gradient_magnitude_, glm::length(g));
    }
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (!stack_2d_) {
        gl_.ActiveTexture(GL_TEXTURE0 + value_unit);
        value_texture_ = make_texture(GL_TEXTURE_3D);
        gl_.TexImage3D(GL_TEXTURE_3D, 0, GL_R32F, dims.x, dims.y, dims.z, 0, GL_RED, GL_FLOAT, values.data());
        if (needs_gradients_) {
            gl_.ActiveTexture(GL_TEXTURE0 + gradient_unit);
            gradient_texture_ = make_texture(GL_TEXTURE_3D);
            gl_.TexImage3D(GL_TEXTURE_3D, 0, GL_RGB32F, dims.x, dims.y, dims.z, 0, GL_RGB, GL_FLOAT, gradients.data());
        }
        return;
    }
    // Three stacks: for axis a, layers along a, each layer an image over the other two axes (plane_axes).
    for (int axis = 0; axis < 3; ++axis) {
        const int u_axis = axis == 0 ? 1 : 0, v_axis = axis == 2 ? 1 : 2;
        const int width = dims[u_axis], height = dims[v_axis], layers = dims[axis];
        std::vector<float> layer_values(values.size());
        std::vector<glm::vec3> layer_gradients(needs_gradients_ ? values.size() : 0);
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

void SlicingRenderer::upload_tables() {
    auto nearest_texture = [&](GLenum target, GLint unit) {
        gl_.ActiveTexture(GL_TEXTURE0 + unit);
        return gl::make_texture(gl_, target, GL_NEAREST);  // nearest entries, as the CPU tables are read
    };
    if (!tables_) {
        // After upload_volume: the 2D tables' gradient axis ends at the gradients' largest magnitude.
        const ClassificationTableSpec spec{classification_, optics_, false, preintegration_resolution_};
        const ClassificationDomain domain{statistics_.min, statistics_.max, volume_->type() != ScalarType::float32,
                                          max_gradient_magnitude_};
        tables_.emplace(function_1d_, function_2d_, spec, domain, step_world_);
    }
    if (const auto& table = tables_->preintegration()) {
        if (!preintegration_) preintegration_.emplace(gl_);
        preintegration_->upload(*table, preintegration_integrals_unit, preintegration_correction_unit);
    } else if (const auto& table_2d = tables_->table_2d()) {
        const ClassificationTable2D& table = *table_2d;
        const std::size_t nv = table.value_entries(), ng = table.gradient_entries();
        const std::vector<glm::vec4> entries = gl::table_2d_entries(table);
        transfer_2d_ = nearest_texture(GL_TEXTURE_2D, transfer_2d_unit);
        gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, GLsizei(nv), GLsizei(ng), 0, GL_RGBA, GL_FLOAT, entries.data());
    } else {
        if (!stack_2d_) upload_table_1d(*tables_->table_1d());  // gl2d fills it per frame, for its stack's spacing
    }
}

void SlicingRenderer::upload_table_1d(const ClassificationTable& table) {
    std::vector<glm::vec4> entries(table.size());
    for (std::size_t n = 0; n < entries.size(); ++n)
        entries[n] = table.entry(n);
    gl::fill_buffer_texture(gl_, transfer_1d_, GL_RGBA32F, entries.data(), entries.size() * sizeof(glm::vec4),
                            transfer_1d_unit);
}

void SlicingRenderer::bind_common(const Camera& camera, const CameraRays& rays, const ImageSettings& settings) {
    const GLuint id = program_->id();
    gl_.UseProgram(id);
    // The view of the CPU raycaster's CameraRays in the volume's frame, relative to the volume's centre. Built
    // from the rays' basis rather than glm::lookAt(position, look_at, up): a direction matrix with a reflection
    // turns the basis into a left-handed one, which lookAt's cross product would mirror (culling is off, so
    // the flipped winding does not matter).
    const glm::dvec3 forward = rays.view_direction();
    const glm::dvec3 eye = rays.position() - centre_;
    const glm::dvec3 right_unit = glm::normalize(rays.right());
    const glm::dvec3 up_unit = -glm::normalize(rays.down());
    glm::dmat4 view(1.0);
    for (int column = 0; column < 3; ++column) {
        view[column][0] = right_unit[column];
        view[column][1] = up_unit[column];
        view[column][2] = -forward[column];
    }
    view[3] = glm::dvec4(-glm::dot(right_unit, eye), -glm::dot(up_unit, eye), glm::dot(forward, eye), 1.0);
    const double radius = 0.5 * glm::length(volume_->bounds_max() - volume_->bounds_min()) + 1e-6;
    const double distance = glm::dot(-eye, forward);  // the centre's depth in front of the camera
    const double aspect = static_cast<double>(settings.width) / settings.height;
    glm::dmat4 projection;
    double near_plane = 0.0;
    if (camera.projection == Projection::orthographic) {
        // Orthographic rays start on the camera's plane (t >= 0), so nothing behind it is drawn.
        const double half_height = 0.5 * camera.height;
        projection = glm::ortho(-half_height * aspect, half_height * aspect, -half_height, half_height, 0.0,
                                std::max(distance + radius * 1.01, 1e-6));
    } else {
        near_plane = std::max(distance - radius * 1.01, radius * 1e-4);
        projection = glm::perspective(glm::radians(camera.fov_y), aspect, near_plane,
                                      std::max(distance + radius * 1.01, near_plane * 2.0));
    }
    set_volume_uniforms(*program_, glm::mat4(projection * view), forward);
    // Each fragment's ray, for its slab's length along it (slice.frag.glsl, slab_path).
    gl_.Uniform1i(program_->uniform("perspective"), camera.projection == Projection::perspective);
    gl_.Uniform3f(program_->uniform("eye"), float(eye.x), float(eye.y), float(eye.z));
    gl_.Uniform3f(program_->uniform("view_forward"), float(forward.x), float(forward.y), float(forward.z));
    gl_.Uniform1f(program_->uniform("near_depth"), float(near_plane));
    if (shading_) gl::set_phong_uniforms(gl_, *program_, *shading_, forward);
}

void SlicingRenderer::set_volume_uniforms(const gl::Program& program, const glm::mat4& view_projection,
                                          const glm::dvec3& back_direction) {
    gl_.UseProgram(program.id());
    gl_.UniformMatrix4fv(program.uniform("view_projection"), 1, GL_FALSE, &view_projection[0][0]);
    const glm::dvec3 dims(volume_->dims());
    const glm::dvec3 texture_scale = 1.0 / (volume_->spacing() * dims);
    const glm::dvec3 texture_offset = ((centre_ - volume_->origin()) / volume_->spacing() + 0.5) / dims;
    gl_.Uniform3f(program.uniform("texture_scale"), float(texture_scale.x), float(texture_scale.y),
                  float(texture_scale.z));
    gl_.Uniform3f(program.uniform("texture_offset"), float(texture_offset.x), float(texture_offset.y),
                  float(texture_offset.z));
    const double value_min = statistics_.min;
    const double value_width = statistics_.max > statistics_.min ? statistics_.max - statistics_.min : 1.0;
    gl_.Uniform2f(program.uniform("value_mapping"), float(value_min), float(1.0 / value_width));
    gl_.Uniform1f(program.uniform("gradient_scale"),
                  max_gradient_magnitude_ > 0 ? 1.0f / max_gradient_magnitude_ : 0.0f);
    const glm::dvec3 back = back_direction * step_world_ * texture_scale;
    gl_.Uniform3f(program.uniform("back_offset"), float(back.x), float(back.y), float(back.z));
    // The box of voxel centres the slice polygons fill (pre-integration cuts its slabs at it).
    const glm::dvec3 box_min = 0.5 / dims, box_max = 1.0 - 0.5 / dims;
    gl_.Uniform3f(program.uniform("box_min"), float(box_min.x), float(box_min.y), float(box_min.z));
    gl_.Uniform3f(program.uniform("box_max"), float(box_max.x), float(box_max.y), float(box_max.z));
    gl_.Uniform1i(program.uniform(stack_2d_ ? "value_layers" : "value_texture"), value_unit);
    gl_.Uniform1i(program.uniform(stack_2d_ ? "gradient_layers" : "gradient_texture"), gradient_unit);
    gl_.Uniform1i(program.uniform("transfer_1d"), transfer_1d_unit);
    gl_.Uniform1i(program.uniform("transfer_2d"), transfer_2d_unit);
    if (preintegration_) preintegration_->bind(program, preintegration_integrals_unit, preintegration_correction_unit);
}

int SlicingRenderer::draw_3d(const glm::dvec3& forward) {
    // View-aligned slices step_world apart, back to front, each the plane's polygon inside the volume's box.
    const glm::dvec3 lo = volume_->bounds_min(), hi = volume_->bounds_max();
    set_slab_uniforms(forward, step_world_);
    std::vector<glm::vec3> triangles;
    int slices = 0;
    for (double offset : gl::slice_offsets(lo, hi, forward, step_world_, world_anchored_phase(*volume_, forward))) {
        const std::vector<glm::dvec3> polygon = gl::slice_polygon(lo, hi, forward, offset);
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
    gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(triangles.size() * sizeof(glm::vec3)), triangles.data(), GL_STREAM_DRAW);
    gl_.DrawArrays(GL_TRIANGLES, 0, GLsizei(triangles.size()));
    return slices;
}

int SlicingRenderer::draw_half_angle(const gl::HalfAngleSlicing& slicing, const glm::dvec3& to_light) {
    // Slice polygons nearest the light first, each slice's triangles a range of one vertex buffer.
    const glm::dvec3 lo = volume_->bounds_min(), hi = volume_->bounds_max();
    std::vector<glm::vec3> triangles;
    std::vector<std::pair<GLint, GLsizei>> ranges;
    for (double offset : gl::half_angle_offsets(lo, hi, slicing, world_anchored_phase(*volume_, -slicing.normal))) {
        const std::vector<glm::dvec3> polygon = gl::slice_polygon(lo, hi, -slicing.normal, offset);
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
    const glm::mat4 light_projection(gl::light_view_projection(to_light, radius));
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

int SlicingRenderer::draw_2d(const glm::dvec3& forward) {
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
    gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(triangles.size() * sizeof(glm::vec3)), triangles.data(), GL_STREAM_DRAW);
    gl_.DrawArrays(GL_TRIANGLES, 0, GLsizei(triangles.size()));
    return slice_count;
}

Image SlicingRenderer::render(const Camera& camera, const ImageSettings& settings, RenderStats* stats) {
    // Validates the camera like the CPU path, and marches in the volume's frame as it does.
    const CameraRays rays = CameraRays(camera, settings.width, settings.height).in_frame_of(*volume_);
    const glm::dvec3 forward = rays.view_direction();
    context_.make_current();
    const auto start = Clock::now();
    // MIP keeps 1 + the normalised maximum in the target and accumulates nothing: a 16-bit float would quantise it
    // to 2^-10 of the data range (an 8-bit one to 1/255), so MIP always keeps it in 32-bit float, whatever
    // gl.framebuffer (the accumulation's precision) says.
    const GlOptions::Framebuffer format =
        optics_ == Optics::maximum_intensity ? GlOptions::Framebuffer::rgba32f : options_.framebuffer;
    target_->bind(settings.width, settings.height, format, scratch_unit);
    gl_.Disable(GL_DEPTH_TEST);
    gl_.Disable(GL_CULL_FACE);
    gl_.Disable(GL_MULTISAMPLE);  // multisampling seams the box edges
    // Clear to (background, 0) and blend "over" with premultiplied colours: the result is C + (1 - A) * background
    // with A the accumulated opacity, the CPU raycaster's convention.
    gl_.ClearColor(float(settings.background.r), float(settings.background.g), float(settings.background.b), 0.0f);
    gl_.Clear(GL_COLOR_BUFFER_BIT);
    gl_.Enable(GL_BLEND);
    if (optics_ == Optics::maximum_intensity) {
        // MIP: each fragment writes 1 + its normalised value; GL_MAX keeps the largest, 0 where no slice lies.
        gl_.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
        gl_.Clear(GL_COLOR_BUFFER_BIT);
        gl_.BlendEquation(GL_MAX);
    } else {
        // Absorption writes (0, alpha) and emission (colour * depth, 0): "over" gives background * T and
        // background + sum of emission respectively, with the same blend function.
        gl_.BlendEquation(GL_FUNC_ADD);
    }
    gl_.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl_.BindVertexArray(vertex_array_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, vertex_buffer_);
    bind_common(camera, rays, settings);
    // Every sampler's texture, bound each frame: nothing else may have left another texture on its unit.
    const std::pair<GLint, std::pair<GLenum, GLuint>> tables[] = {
        {transfer_1d_unit, {GL_TEXTURE_BUFFER, transfer_1d_.texture}},
        {transfer_2d_unit, {GL_TEXTURE_2D, transfer_2d_}}};
    for (const auto& [unit, texture] : tables) {
        gl_.ActiveTexture(GL_TEXTURE0 + unit);
        gl_.BindTexture(texture.first, texture.second);
    }
    int slices = 0;
    bool composited_under = false;
    if (stack_2d_) {
        slices = draw_2d(forward);
    } else if (shadows_) {
        // Towards the light: the shading's fixed light, or a headlight at the camera.
        const glm::dvec3 to_light = shadow_light_ ? *shadow_light_ : -forward;
        const gl::HalfAngleSlicing slicing = gl::half_angle_slicing(forward, to_light, step_world_);
        if (camera.projection == Projection::perspective &&
            !gl::slices_sorted_for_eye(volume_->bounds_min(), volume_->bounds_max(), slicing, rays.position()))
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
        slices = draw_half_angle(slicing, to_light);
    } else {
        slices = draw_3d(forward);
    }

    // MIP's framebuffer holds values above 1 until they are classified: read it unclamped.
    std::vector<glm::vec4> pixels = target_->read_pixels();
    if (optics_ == Optics::maximum_intensity) classify_maxima(pixels, settings.background);
    if (composited_under) {
        const glm::vec3 background(settings.background);
        for (glm::vec4& pixel : pixels)
            pixel += glm::vec4(background * (1.0f - pixel.a), 0.0f);
    }
    const Image image = target_->to_image(std::move(pixels));
    check("rendering");
    const double seconds = seconds_since(start);
    if (stats) {
        *stats = RenderStats{};
        stats->seconds = seconds;
        stats->setup_seconds = upload_seconds_;
        stats->threads = 1;
    }
    if (stats) {
        stats->gl = gl::frame_stats(
            {context_, gl_renderer_, gl_version_, upload_seconds_, variant_, format, target_->non_finite_channels()});
        stats->gl->slices_drawn = slices;
        stats->gl->light_buffer_size = shadows_ ? light_buffer_size_ : 0;
    }
    return image;
}

void SlicingRenderer::classify_maxima(std::vector<glm::vec4>& pixels, const glm::dvec3& background) const {
    // The maximum's transfer-function entry with the function's own (unit-distance) opacity, as the CPU's MIP.
    const double value_min = statistics_.min;
    const double value_width = statistics_.max > statistics_.min ? statistics_.max - statistics_.min : 1.0;
    const ClassificationTable& table = *tables_->table_1d();
    const glm::vec3 back(background);
    for (glm::vec4& pixel : pixels) {
        if (!(pixel.r >= 1.0f)) {
            pixel = glm::vec4(back, 0.0f);
            continue;
        }
        const double value = value_min + (double(pixel.r) - 1.0) * value_width;
        const glm::vec4& entry = table.lookup(static_cast<float>(value));
        pixel = glm::vec4(glm::vec3(entry) * entry.a + (1.0f - entry.a) * back, entry.a);
    }
}

std::unique_ptr<GlRendererState> gl::make_slicing_renderer(const Scene& scene, GlContext& context) {
    return std::make_unique<SlicingRenderer>(scene, context);
}

GlRenderer::GlRenderer(const Scene& scene, GlContext& context)
    : kind_(scene.renderer),
      state_(scene.renderer == RendererKind::glray ? gl::make_raycaster(scene, context)
                                                   : gl::make_slicing_renderer(scene, context)),
      two_dimensional_(scene.transfer_function_2d.has_value()) {}
GlRenderer::~GlRenderer() = default;

const RenderPlan& GlRenderer::plan() const {
    return state_->plan();
}
double GlRenderer::setup_seconds() const {
    return state_->setup_seconds();
}

Image GlRenderer::render_frame(const Camera& camera, const ImageSettings& image, const RenderOptions& options,
                               RenderStats* stats) {
    if (options.cancel && options.cancel->load()) return Image(image.width, image.height);
    Image frame = state_->render(camera, image, stats);
    if (options.progress) options.progress(1.0);
    return frame;
}

void GlRenderer::set_transfer_functions(const TransferFunction1D& function,
                                        const std::optional<TransferFunction2D>& function_2d) {
    require_same_transfer_function_kind(two_dimensional_, function_2d, kind_);
    state_->set_transfer_functions(function, function_2d);
}

}  // namespace volren
