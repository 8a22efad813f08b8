// The slicing renderers' shared part (slicing_renderer.h): set-up from the scene, the tables, the frame's view and
// blending, the read-back.

#include "slicing_renderer.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/geometric.hpp>

#include <volren/core/error.h>
#include <volren/core/prepared_volume.h>
#include <volren/core/ray_sampling.h>
#include <volren/core/renderer_capabilities.h>

namespace volren {
namespace gl {

SlicingRenderer::SlicingRenderer(const Scene& scene, GlContext& context, bool stack_2d)
    : context_(context),
      scene_(scene),
      classification_(scene.classification),
      optics_(scene.optics),
      // Shaded in the volume's frame, where the rays march (PhongShading::in_frame_of).
      shading_(scene.shading && scene.volume ? std::optional(scene.shading->in_frame_of(*scene.volume))
                                             : scene.shading),
      filter_(scene.filter),
      options_(scene.gl),
      volume_(scene.volume),
      table_1d_per_frame_(stack_2d) {
    const std::string name(to_string(scene.renderer));
    if (!volume_) throw Error(name + ": the scene's volume is not loaded");
    require_supported(scene, scene.renderer);  // scenes built in code skip the parser, which checks it

    gl_ = load_functions(context_, name);
    target_.emplace(gl_);
    gl_renderer_ = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
    gl_version_ = reinterpret_cast<const char*>(gl_.GetString(GL_VERSION));
    gl_.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max_3d_texture_);
    gl_.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_2d_texture_);
    gl_.GetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers_);

    centre_ = 0.5 * (volume_->bounds_min() + volume_->bounds_max());
    // require_supported bounded the slices a step gives (renderer_capabilities.cpp, unsupported_step).
    step_world_ = checked_step_world(*volume_, scene.sampling.step);
    // The render plan decides what the shader holds: no lighting (and no gradient texture) where the optical model
    // has no emission or the scene is unshaded, gradients only for lighting or a 2D transfer function.
    plan_ = make_render_plan(scene);
    if (!plan_.shading) shading_.reset();
    needs_gradients_ = plan_.gradients;

    // The shader variant holds only the code the scene needs (the render plan's stages, as #defines).
    const std::vector<ShaderDefine> defines{{"STACK_2D", stack_2d ? 1 : 0},
                                            {"CLASSIFY_2D", scene.transfer_function_2d ? 1 : 0},
                                            {"GRADIENT_OPACITY", scene.gradient_opacity ? 1 : 0},
                                            {"PREINTEGRATED", classification_ == Classification::preintegrated},
                                            {"SHADING", shading_ ? 1 : 0},
                                            {"ABSORPTION", optics_ == Optics::absorption},
                                            {"EMISSION", optics_ == Optics::emission},
                                            {"MAXIMUM_INTENSITY", optics_ == Optics::maximum_intensity},
                                            {"MINIMUM_INTENSITY", optics_ == Optics::minimum_intensity},
                                            {"AVERAGE_INTENSITY", optics_ == Optics::average_intensity},
                                            {"ADDITIVE", optics_ == Optics::additive},
                                            {"SHADOWS", scene.shadows ? 1 : 0}};
    for (const ShaderDefine& define : defines)
        if (define.value) variant_ += (variant_.empty() ? "" : " ") + define.name;
    if (variant_.empty()) variant_ = "base";
    program_.emplace(gl_, "slice.vert.glsl",
                     std::vector<std::string_view>{"table_index.glsl", "phong.glsl", "opacity.glsl",
                                                   "preintegration.glsl", "cut.glsl", "slice.frag.glsl"},
                     defines);
}

void SlicingRenderer::finish_setup() {
    const auto start = Clock::now();
    // Values as 32-bit float (NaN kept, so the shader sees it), gradients as float RGB in world units: the
    // prepared volume's (core/prepared_volume.h), uploaded.
    PreparedVolume prepared(volume_);
    statistics_ = prepared.statistics();
    if (needs_gradients_) prepared.prepare_gradients(scene_.gradient);
    max_gradient_magnitude_ = prepared.max_gradient_magnitude();
    std::vector<float> converted;  // uint8, converted here into the texture's format
    const float* values = prepared.float_voxels();
    if (!values) values = (converted = float_values(*volume_)).data();
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    upload_volume_textures(values, prepared.gradients());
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
    if (transfer_2d_) gl_.DeleteTextures(1, &transfer_2d_);
    if (vertex_buffer_) gl_.DeleteBuffers(1, &vertex_buffer_);
    delete_buffer_texture(gl_, transfer_1d_);
    delete_buffer_texture(gl_, gradient_opacity_);
    if (vertex_array_) gl_.DeleteVertexArrays(1, &vertex_array_);
    preintegration_.reset();
    program_.reset();
    target_.reset();
}

void SlicingRenderer::set_transfer_functions(const TransferFunction1D& function,
                                             const std::optional<TransferFunction2D>& function_2d,
                                             const std::optional<GradientOpacity>& gradient_opacity) {
    context_.make_current();
    Scene edited = scene_;
    edited.transfer_function = function;
    edited.transfer_function_2d = function_2d;
    edited.gradient_opacity = gradient_opacity;
    plan_ = make_render_plan(edited);
    scene_ = std::move(edited);
    tables_->set_transfer_functions(function, function_2d, gradient_opacity);
    delete_buffer_texture(gl_, transfer_1d_);
    if (transfer_2d_) {
        gl_.DeleteTextures(1, &transfer_2d_);
        transfer_2d_ = 0;
    }
    upload_tables();
    check("uploading the transfer function");
}

void SlicingRenderer::upload_tables() {
    auto nearest_texture = [&](GLenum target, GLint unit) {
        gl_.ActiveTexture(GL_TEXTURE0 + unit);
        return gl::make_texture(gl_, target, GL_NEAREST);  // nearest entries, as the CPU tables are read
    };
    if (!tables_) {
        // The 1D and pre-integration tables are texture buffers: one too large is refused before it is built.
        require_buffer_texels(
            gl_, table_texels(scene_, statistics_, volume_->type() != ScalarType::float32),
            classification_ == Classification::preintegrated ? "preintegration.resolution" : "transfer_function");
        // After upload_volume: the 2D tables' gradient axis ends at the gradients' largest magnitude.
        const ClassificationTableSpec spec{classification_, optics_, false, scene_.preintegration.resolution};
        const ClassificationDomain domain{statistics_.min, statistics_.max, volume_->type() != ScalarType::float32,
                                          max_gradient_magnitude_};
        tables_.emplace(scene_.transfer_function, scene_.transfer_function_2d, scene_.gradient_opacity, spec, domain,
                        step_world_);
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
        if (!table_1d_per_frame_) upload_table_1d(*tables_->table_1d());
    }
    if (const auto& factors = tables_->gradient_opacity_table())
        fill_buffer_texture(gl_, gradient_opacity_, GL_R32F, factors->entries().data(), factors->size() * sizeof(float),
                            gradient_opacity_unit);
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
    if (shading_) set_phong_uniforms(gl_, *program_, *shading_, forward);
}

void SlicingRenderer::set_volume_uniforms(const Program& program, const glm::mat4& view_projection,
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
    gl_.Uniform1f(program.uniform("opacity_unit"), float(scene_.transfer_function.opacity_unit_distance));
    const glm::dvec2 average = scene_.average_range ? glm::dvec2(scene_.average_range->low, scene_.average_range->high)
                                                    : glm::dvec2(-3.4e38, 3.4e38);
    gl_.Uniform2f(program.uniform("average_range"), float(average.x), float(average.y));
    const glm::dvec3 back = back_direction * step_world_ * texture_scale;
    gl_.Uniform3f(program.uniform("back_offset"), float(back.x), float(back.y), float(back.z));
    // The box of voxel centres the slice polygons fill (pre-integration cuts its slabs at it).
    const glm::dvec3 box_min = 0.5 / dims, box_max = 1.0 - 0.5 / dims;
    gl_.Uniform3f(program.uniform("box_min"), float(box_min.x), float(box_min.y), float(box_min.z));
    gl_.Uniform3f(program.uniform("box_max"), float(box_max.x), float(box_max.y), float(box_max.z));
    set_cut_uniforms(gl_, program, index_space_half_spaces(scene_.cut, *volume_), dims);
    set_sampler_uniforms(program);
    gl_.Uniform1i(program.uniform("transfer_1d"), transfer_1d_unit);
    gl_.Uniform1i(program.uniform("transfer_2d"), transfer_2d_unit);
    if (const auto& factors = tables_->gradient_opacity_table()) {
        const TableIndex index = factors->index_mapping();
        gl_.Uniform1i(program.uniform("gradient_opacity_table"), gradient_opacity_unit);
        gl_.Uniform3f(program.uniform("gradient_opacity_index"), index.minimum, index.scale, index.last);
    }
    if (preintegration_) preintegration_->bind(program, preintegration_integrals_unit, preintegration_correction_unit);
}

void SlicingRenderer::draw_triangles(const std::vector<glm::vec3>& triangles) {
    gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(triangles.size() * sizeof(glm::vec3)), triangles.data(), GL_STREAM_DRAW);
    gl_.DrawArrays(GL_TRIANGLES, 0, GLsizei(triangles.size()));
}

Image SlicingRenderer::render(const Camera& camera, const ImageSettings& settings, RenderStats* stats) {
    // Validates the camera like the CPU path, and marches in the volume's frame as it does.
    const CameraRays rays = CameraRays(camera, settings.width, settings.height).in_frame_of(*volume_);
    context_.make_current();
    const auto start = Clock::now();
    // MIP keeps 1 + the normalised maximum in the target and accumulates nothing: a 16-bit float would quantise it
    // to 2^-10 of the data range (an 8-bit one to 1/255), so MIP always keeps it in 32-bit float, whatever
    // gl.framebuffer (the accumulation's precision) says.
    // The minimum and the average's sums likewise.
    const bool classified_after = classifies_once_per_ray(optics_);
    const GlOptions::Framebuffer format = classified_after ? GlOptions::Framebuffer::rgba32f : options_.framebuffer;
    target_->bind(settings.width, settings.height, format, scratch_unit);
    gl_.Disable(GL_DEPTH_TEST);
    gl_.Disable(GL_CULL_FACE);
    gl_.Disable(GL_MULTISAMPLE);  // multisampling seams the box edges
    // Clear to (background, 0) and blend "over" with premultiplied colours: the result is C + (1 - A) * background
    // with A the accumulated opacity, the CPU raycaster's convention.
    gl_.ClearColor(float(settings.background.r), float(settings.background.g), float(settings.background.b), 0.0f);
    gl_.Clear(GL_COLOR_BUFFER_BIT);
    gl_.Enable(GL_BLEND);
    if (classified_after) {
        // MIP: each fragment writes 1 + its normalised value; GL_MAX keeps the largest, 0 where no slice lies. The
        // minimum writes 2 - it, the average adds (value x length, length).
        gl_.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
        gl_.Clear(GL_COLOR_BUFFER_BIT);
        gl_.BlendEquation(optics_ == Optics::average_intensity ? GL_FUNC_ADD : GL_MAX);
    } else {
        // Absorption writes (0, alpha) and emission (colour * depth, 0): "over" gives background * T and
        // background + sum of emission respectively, with the same blend function.
        gl_.BlendEquation(GL_FUNC_ADD);
    }
    if (optics_ == Optics::average_intensity) gl_.BlendFunc(GL_ONE, GL_ONE);
    else gl_.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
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
    bool composited_under = false;
    const int slices = draw(camera, rays, composited_under);

    // MIP's framebuffer holds values above 1 until they are classified: read it unclamped.
    std::vector<glm::vec4> pixels = target_->read_pixels();
    if (classified_after) classify_maxima(pixels, settings.background);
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
        stats->gl = frame_stats(
            {context_, gl_renderer_, gl_version_, upload_seconds_, variant_, format, target_->non_finite_channels()});
        stats->gl->slices_drawn = slices;
        add_frame_stats(*stats->gl);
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
        // Nothing drawn: 0 (MIP, minimum: each fragment writes at least 1; average: no length in range).
        const bool drawn = optics_ == Optics::average_intensity ? pixel.g > 0.0f : pixel.r >= 1.0f;
        if (!drawn) {
            pixel = glm::vec4(back, 0.0f);
            continue;
        }
        const double value = optics_ == Optics::average_intensity   ? double(pixel.r) / double(pixel.g)
                             : optics_ == Optics::minimum_intensity ? value_min + (2.0 - double(pixel.r)) * value_width
                                                                    : value_min + (double(pixel.r) - 1.0) * value_width;
        const glm::vec4& entry = table.lookup(static_cast<float>(value));
        pixel = glm::vec4(glm::vec3(entry) * entry.a + (1.0f - entry.a) * back, entry.a);
    }
}

}  // namespace gl

std::unique_ptr<GlRendererState> gl::make_slicing_renderer(const Scene& scene, GlContext& context) {
    if (scene.renderer == RendererKind::gl2d) return make_stack_renderer(scene, context);
    if (scene.renderer == RendererKind::gl3d) return make_view_slice_renderer(scene, context);
    throw Error("gl: renderer '" + std::string(to_string(scene.renderer)) + "' is not a slicing renderer");
}

}  // namespace volren
