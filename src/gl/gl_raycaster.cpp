// glray: the single-pass GPU raycaster (Krüger & Westermann 2003; Röttger et al. 2003) behind GlRenderer. A
// full-screen triangle starts one ray per pixel in shaders/raycast.frag.glsl, which marches the CPU raycaster's
// lattice front to back with early termination and empty-space skipping. The classification tables are the CPU's
// own (ClassificationTable, ClassificationTable2D, PreintegrationTable) in texture buffers, indexed as the CPU
// indexes them; the min-max macrocell grid is built once on the GPU by a compute pass and classified against the
// current table by a second one (shaders/macrocell_*.comp.glsl). Shadows read the CPU's light volume, swept by a
// third compute pass (src/gl/light_volume.h), once for a fixed light and per frame for a headlight.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <glad/gl.h>
#include <glm/geometric.hpp>

#include <volren/core/classification_table.h>
#include <volren/core/classification_tables.h>
#include <volren/core/error.h>
#include <volren/core/gradient.h>
#include <volren/core/preintegration_table.h>
#include <volren/core/prepared_volume.h>
#include <volren/core/ray_sampling.h>
#include <volren/core/render_plan.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/core/transfer_function_2d.h>

#include "gl_program.h"
#include "gl_resources.h"
#include "light_volume.h"
#include "preintegration_buffers.h"
#include "renderer_state.h"
#include "shader_constants.h"

namespace volren {

namespace {

// Texture units, fixed per sampler.
enum Unit : GLint {
    value_unit = 0,
    gradient_unit = 1,
    table_unit = 2,  ///< the 1D, 2D or pre-integration table (one of them per scene)
    cell_radius_unit = 3,
    opaque_count_unit = 4,
    light_volume_unit = 5,  ///< shadows: the light volume's transmittance
    base_table_unit = 6,    ///< shadows: the unit-distance table the light volume's extinction comes from
    scratch_unit = 7,
    preintegration_integrals_unit = 8,   ///< pre-integrated: the antiderivatives (preintegration.glsl)
    preintegration_correction_unit = 9,  ///< pre-integrated: the self-attenuation corrections
    gradient_opacity_unit = 10,          ///< gradient opacity: its factors (GradientOpacityTable)
};

constexpr int cell_size = macrocell_size;  // voxels per macrocell edge (ray_sampling.h)
constexpr int counters_per_row = gl::raycast_counters_per_row;

using gl::BufferTexture;

class Raycaster final : public GlRendererState {
public:
    Raycaster(const Scene& scene, GlContext& context);
    ~Raycaster() override;
    Image render(const Camera& camera, const ImageSettings& settings, RenderStats* stats) override;
    const RenderPlan& plan() const override { return plan_; }
    double setup_seconds() const override { return upload_seconds_ + classify_seconds_; }
    void set_transfer_functions(const TransferFunction1D& function,
                                const std::optional<TransferFunction2D>& function_2d,
                                const std::optional<GradientOpacity>& gradient_opacity) override;

private:
    void upload_volume(const PreparedVolume& prepared);
    void build_macrocell_ranges();
    void upload_tables();
    void classify_macrocells();
    /// Shadows: the unit-distance table into the light volume, which a fixed light then sweeps at once.
    void prepare_light_volume();
    void bind_volume_textures() {
        gl_.ActiveTexture(GL_TEXTURE0 + value_unit);
        gl_.BindTexture(GL_TEXTURE_3D, value_texture_);
        gl_.ActiveTexture(GL_TEXTURE0 + gradient_unit);
        gl_.BindTexture(GL_TEXTURE_3D, gradient_texture_);
    }

    GlContext& context_;
    GladGLContext gl_{};
    Scene scene_;  ///< as rendered: its transfer functions the latest set
    RenderPlan plan_;
    std::optional<ClassificationTables> tables_;  ///< the shared tables (classification_tables.h), uploaded
    Classification classification_;
    std::optional<PhongShading> shading_;
    GradientOperator gradient_operator_;
    Filter filter_;
    GlOptions options_;
    Sampling sampling_;
    std::size_t preintegration_resolution_;
    std::shared_ptr<const Volume> volume_;
    VolumeStatistics statistics_;
    double step_world_ = 0.0;
    float max_gradient_magnitude_ = 0.0f;
    bool needs_gradients_ = false;
    std::string variant_;
    std::optional<Shadows> shadows_;
    std::optional<glm::dvec3> shadow_light_;  ///< towards the fixed light; nullopt: a headlight (along the view)
    std::optional<gl::LightVolume> light_volume_;
    std::optional<gl::PreintegrationBuffers> preintegration_;  ///< pre-integrated: what the march evaluates
    double step_voxels_ = 0.0;                                 ///< sampling.step, for messages
    double light_volume_seconds_ = 0.0;                        ///< the last sweep

    std::optional<gl::Program> program_, ranges_program_, classify_program_, distance_program_;
    std::optional<gl::RenderTarget> target_;
    GLuint value_texture_ = 0, gradient_texture_ = 0;
    GLuint ranges_texture_ = 0;
    GLuint cell_radius_[2] = {0, 0};  ///< the distance map's two Jacobi buffers
    int final_radius_ = 0;            ///< which of them holds the result
    glm::ivec3 cell_dims_{0};
    BufferTexture table_, opaque_count_;
    BufferTexture gradient_opacity_;  ///< gradient opacity's factors
    TableIndex value_index_, gradient_index_;
    int value_entries_ = 0;  ///< row length of the 2D or pre-integration table
    GLuint vertex_array_ = 0, counters_ = 0;
    double upload_seconds_ = 0.0, classify_seconds_ = 0.0;
    std::string gl_renderer_, gl_version_;
};

/// raycast.frag.glsl's BLEND_MODE: 0 for emission-absorption.
int blend_mode_define(Optics optics) {
    switch (optics) {
    case Optics::maximum_intensity: return 1;
    case Optics::minimum_intensity: return 2;
    case Optics::average_intensity: return 3;
    case Optics::additive: return 4;
    case Optics::isosurface: return 5;
    default: return 0;
    }
}

std::string variant_name(const Scene& scene) {
    std::string name = std::string(to_string(scene.classification)) + " " + (scene.transfer_function_2d ? "2d" : "1d") +
                       " " + std::string(to_string(scene.filter));
    if (scene.shading) name += " phong";
    if (scene.sampling.empty_space_skipping) name += " skipping";
    if (scene.sampling.early_termination < 1.0) name += " early-termination";
    if (scene.sampling.jitter) name += " jitter";
    if (scene.shadows) name += " shadows";
    if (scene.gradient_opacity) name += " gradient-opacity";
    // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on " " + std::string(...).
    if (scene.optics != Optics::emission_absorption) name.append(" ").append(to_string(scene.optics));
    return name;
}

Raycaster::Raycaster(const Scene& scene, GlContext& context)
    : context_(context),
      scene_(scene),
      classification_(scene.classification),
      // Shaded in the volume's frame, where the rays march (PhongShading::in_frame_of).
      shading_(scene.shading && scene.volume ? std::optional(scene.shading->in_frame_of(*scene.volume))
                                             : scene.shading),
      gradient_operator_(scene.gradient),
      filter_(scene.filter),
      options_(scene.gl),
      sampling_(scene.sampling),
      preintegration_resolution_(scene.preintegration.resolution),
      volume_(scene.volume),
      variant_(variant_name(scene)),
      shadows_(scene.shadows) {
    if (!volume_) throw Error("glray: the scene's volume is not loaded");
    require_supported(scene, RendererKind::glray);  // scenes built in code skip the parser, which checks it
    step_world_ = checked_step_world(*volume_, scene.sampling.step);
    plan_ = make_render_plan(scene);

    gl_ = gl::load_functions(context_, "glray");
    target_.emplace(gl_);
    gl_renderer_ = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
    gl_version_ = reinterpret_cast<const char*>(gl_.GetString(GL_VERSION));
    step_voxels_ = scene.sampling.step;
    const glm::ivec3 dims = volume_->dims();
    GLint max_3d = 0;
    gl_.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max_3d);
    const int largest = std::max({dims.x, dims.y, dims.z});
    if (largest > max_3d)
        throw Error("glray: the volume's " + std::to_string(largest) +
                    " voxels along an axis exceed GL_MAX_3D_TEXTURE_SIZE " + std::to_string(max_3d));

    // The prepared volume (core/prepared_volume.h): its range, float voxels and gradients are what is uploaded.
    PreparedVolume prepared(volume_);
    statistics_ = prepared.statistics();
    // The plan's gradients (lighting, a 2D function, gradient opacity), and whenever the shader is built with
    // SHADING, which samples them.
    needs_gradients_ = plan_.gradients || shading_.has_value();
    if (needs_gradients_) prepared.prepare_gradients(gradient_operator_);
    max_gradient_magnitude_ = prepared.max_gradient_magnitude();
    // Eq. 3.7's light is the shading's, as on the CPU: a headlight without shading.
    if (shadows_ && shading_ && !shading_->headlight) shadow_light_ = shading_->light_direction;  // in the frame
    const int filter_define = filter_ == Filter::nearest ? 0 : filter_ == Filter::trilinear ? 1 : 2;
    const bool preintegrated = classification_ == Classification::preintegrated;
    program_.emplace(gl_, "raycast.vert.glsl",
                     std::vector<std::string_view>{"table_index.glsl", "phong.glsl", "opacity.glsl",
                                                   "preintegration.glsl", "cut.glsl", "raycast.frag.glsl"},
                     std::vector<gl::ShaderDefine>{{"FILTER", filter_define},
                                                   {"CLASSIFY_2D", scene_.transfer_function_2d ? 1 : 0},
                                                   {"GRADIENT_OPACITY", scene_.gradient_opacity ? 1 : 0},
                                                   {"PREINTEGRATED", preintegrated ? 1 : 0},
                                                   {"SHADING", shading_ ? 1 : 0},
                                                   {"SHADOWS", shadows_ ? 1 : 0},
                                                   {"BLEND_MODE", blend_mode_define(scene_.optics)}});
    if (shadows_)
        light_volume_.emplace(gl_, dims, volume_->spacing(), shadows_->stride(),
                              scene_.transfer_function_2d.has_value(), scene_.gradient_opacity.has_value(),
                              index_space_half_spaces(scene_.cut, *volume_));
    const auto start = Clock::now();
    upload_volume(prepared);
    upload_tables();
    if (sampling_.empty_space_skipping) {
        ranges_program_.emplace(gl_, std::vector<std::string_view>{"macrocell_ranges.comp.glsl"},
                                std::vector<gl::ShaderDefine>{});
        classify_program_.emplace(gl_,
                                  std::vector<std::string_view>{"table_index.glsl", "macrocell_classify.comp.glsl"},
                                  std::vector<gl::ShaderDefine>{{"CLASSIFY_2D", scene_.transfer_function_2d ? 1 : 0},
                                                                {"PREINTEGRATED", preintegrated ? 1 : 0},
                                                                {"ISOSURFACE", scene_.optics == Optics::isosurface}});
        distance_program_.emplace(gl_, std::vector<std::string_view>{"macrocell_distance.comp.glsl"},
                                  std::vector<gl::ShaderDefine>{});
        build_macrocell_ranges();
    }
    gl_.GenVertexArrays(1, &vertex_array_);
    gl_.GenBuffers(1, &counters_);
    gl_.Finish();
    gl::check_error(gl_, "uploading the volume");
    upload_seconds_ = seconds_since(start);
    if (light_volume_) prepare_light_volume();
    const auto classify_start = Clock::now();
    if (sampling_.empty_space_skipping) classify_macrocells();
    classify_seconds_ = seconds_since(classify_start);
}

Raycaster::~Raycaster() {
    if (!gl_.DeleteTextures) return;
    for (GLuint texture : {value_texture_, gradient_texture_, ranges_texture_, cell_radius_[0], cell_radius_[1]})
        if (texture) gl_.DeleteTextures(1, &texture);
    gl::delete_buffer_texture(gl_, table_);
    gl::delete_buffer_texture(gl_, opaque_count_);
    gl::delete_buffer_texture(gl_, gradient_opacity_);
    if (counters_) gl_.DeleteBuffers(1, &counters_);
    if (vertex_array_) gl_.DeleteVertexArrays(1, &vertex_array_);
    preintegration_.reset();
    program_.reset();
    ranges_program_.reset();
    classify_program_.reset();
    distance_program_.reset();
    light_volume_.reset();
    target_.reset();
}

void Raycaster::upload_volume(const PreparedVolume& prepared) {
    const glm::ivec3 dims = volume_->dims();
    const GLint filter =
        filter_ == Filter::nearest ? GL_NEAREST : GL_LINEAR;  // the B-spline is built on linear fetches
    // Float voxels as prepared; uint8 converted here, into the texture's format.
    std::vector<float> converted;
    const float* values = prepared.float_voxels();
    if (!values) values = (converted = gl::float_values(*volume_)).data();
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl_.ActiveTexture(GL_TEXTURE0 + value_unit);
    value_texture_ = gl::make_texture(gl_, GL_TEXTURE_3D, filter);
    gl_.TexImage3D(GL_TEXTURE_3D, 0, GL_R32F, dims.x, dims.y, dims.z, 0, GL_RED, GL_FLOAT, values);
    if (!needs_gradients_) return;
    const std::vector<glm::vec3>& gradients = prepared.gradients();
    gl_.ActiveTexture(GL_TEXTURE0 + gradient_unit);
    gradient_texture_ = gl::make_texture(gl_, GL_TEXTURE_3D, filter);
    gl_.TexImage3D(GL_TEXTURE_3D, 0, GL_RGB32F, dims.x, dims.y, dims.z, 0, GL_RGB, GL_FLOAT, gradients.data());
}

void Raycaster::upload_tables() {
    // The CPU raycaster's tables, entry for entry (src/cpu/raycaster_data.cpp), and their opaque-entry counts for
    // the macrocell pass. Index scales are computed as the tables compute them, in double, then rounded to float.
    if (!tables_) {
        // Each table is a texture buffer: one too large is refused before it is built.
        gl::require_buffer_texels(
            gl_, gl::table_texels(scene_, statistics_, volume_->type() != ScalarType::float32),
            classification_ == Classification::preintegrated ? "preintegration.resolution" : "transfer_function");
        // After upload_volume: the 2D tables' gradient axis ends at the gradients' largest magnitude.
        const ClassificationTableSpec spec{classification_, scene_.optics, shadows_.has_value(),
                                           preintegration_resolution_};
        const ClassificationDomain domain{statistics_.min, statistics_.max, volume_->type() != ScalarType::float32,
                                          max_gradient_magnitude_};
        tables_.emplace(scene_.transfer_function, scene_.transfer_function_2d, scene_.gradient_opacity, spec, domain,
                        step_world_);
    }
    std::vector<glm::vec4> entries;
    std::vector<std::uint32_t> opaque;
    if (const auto& preintegration = tables_->preintegration()) {
        const PreintegrationTable& table = *preintegration;
        entries = gl::preintegration_entries(table);  // the macrocells' classification reads the entries
        if (!preintegration_) preintegration_.emplace(gl_);
        preintegration_->upload(table, preintegration_integrals_unit, preintegration_correction_unit);
        value_index_ = table.index_mapping();
        value_entries_ = int(table.resolution());
    } else if (const auto& table_2d = tables_->table_2d()) {
        const ClassificationTable2D& table = *table_2d;
        const std::size_t nv = table.value_entries(), ng = table.gradient_entries();
        entries = gl::table_2d_entries(table);
        opaque.assign((nv + 1) * (ng + 1), 0);  // summed-area table of (opacity > 0)
        for (std::size_t g = 0; g < ng; ++g)
            for (std::size_t v = 0; v < nv; ++v)
                opaque[(g + 1) * (nv + 1) + v + 1] = opaque[g * (nv + 1) + v + 1] + opaque[(g + 1) * (nv + 1) + v] -
                                                     opaque[g * (nv + 1) + v] +
                                                     (entries[v + nv * g].a > 0.0f ? 1u : 0u);
        value_index_ = table.value_mapping();
        gradient_index_ = table.gradient_mapping();
        value_entries_ = int(nv);
    } else {
        const ClassificationTable& table = *tables_->table_1d();
        entries.resize(table.size());
        opaque.assign(table.size() + 1, 0);
        for (std::size_t n = 0; n < entries.size(); ++n) {
            entries[n] = table.entry(n);
            opaque[n + 1] = opaque[n] + (entries[n].a > 0.0f ? 1u : 0u);
        }
        value_index_ = table.index_mapping();
    }
    gl::fill_buffer_texture(gl_, table_, GL_RGBA32F, entries.data(), entries.size() * sizeof(glm::vec4), table_unit);
    if (opaque.empty()) gl::delete_buffer_texture(gl_, opaque_count_);
    else
        gl::fill_buffer_texture(gl_, opaque_count_, GL_R32UI, opaque.data(), opaque.size() * sizeof(std::uint32_t),
                                opaque_count_unit);
    if (const auto& factors = tables_->gradient_opacity_table())
        gl::fill_buffer_texture(gl_, gradient_opacity_, GL_R32F, factors->entries().data(),
                                factors->size() * sizeof(float), gradient_opacity_unit);
}

void Raycaster::build_macrocell_ranges() {
    cell_dims_ = (volume_->dims() + cell_size - 1) / cell_size;
    gl_.ActiveTexture(GL_TEXTURE0 + scratch_unit);
    ranges_texture_ = gl::make_texture(gl_, GL_TEXTURE_3D, GL_NEAREST);
    gl_.TexStorage3D(GL_TEXTURE_3D, 1, GL_RGBA32F, cell_dims_.x, cell_dims_.y, cell_dims_.z);
    for (GLuint& texture : cell_radius_) {
        texture = gl::make_texture(gl_, GL_TEXTURE_3D, GL_NEAREST);
        gl_.TexStorage3D(GL_TEXTURE_3D, 1, GL_R8UI, cell_dims_.x, cell_dims_.y, cell_dims_.z);
    }
    // The voxels a sample inside a cell can read, plus one of margin (src/cpu/macrocells.h): nearest and
    // trilinear read the lower corner and one beyond, the B-spline one before and two beyond.
    const bool cubic = filter_ == Filter::tricubic_bspline;
    const GLuint id = ranges_program_->id();
    gl_.UseProgram(id);
    gl_.Uniform1i(ranges_program_->uniform("value_texture"), value_unit);
    gl_.Uniform1i(ranges_program_->uniform("gradient_texture"), gradient_unit);
    gl_.Uniform1i(ranges_program_->uniform("cell_size"), cell_size);
    gl_.Uniform1i(ranges_program_->uniform("filter_behind"), cubic ? 2 : 1);
    gl_.Uniform1i(ranges_program_->uniform("filter_reach"), cubic ? 3 : 2);
    gl_.Uniform1i(ranges_program_->uniform("track_gradient"), scene_.transfer_function_2d ? 1 : 0);
    gl_.ActiveTexture(GL_TEXTURE0 + value_unit);
    gl_.BindTexture(GL_TEXTURE_3D, value_texture_);
    gl_.ActiveTexture(GL_TEXTURE0 + gradient_unit);
    gl_.BindTexture(GL_TEXTURE_3D, gradient_texture_);
    gl_.BindImageTexture(0, ranges_texture_, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    gl_.DispatchCompute(GLuint(cell_dims_.x + 3) / 4, GLuint(cell_dims_.y + 3) / 4, GLuint(cell_dims_.z + 3) / 4);
    gl_.MemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

void Raycaster::classify_macrocells() {
    const GLuint id = classify_program_->id();
    gl_.UseProgram(id);
    gl_.Uniform1i(classify_program_->uniform("opaque_count"), opaque_count_unit);
    gl_.Uniform1i(classify_program_->uniform("preintegration"), table_unit);
    gl_.Uniform3f(classify_program_->uniform("value_index"), value_index_.minimum, value_index_.scale,
                  value_index_.last);
    gl_.Uniform3f(classify_program_->uniform("gradient_index"), gradient_index_.minimum, gradient_index_.scale,
                  gradient_index_.last);
    gl_.Uniform1i(classify_program_->uniform("value_entries"), value_entries_);
    if (scene_.optics == Optics::isosurface) {
        const std::vector<float> iso(scene_.isosurfaces.values.begin(), scene_.isosurfaces.values.end());
        gl_.Uniform1i(classify_program_->uniform("iso_count"), GLint(iso.size()));
        gl_.Uniform1fv(classify_program_->uniform("iso_values"), GLsizei(iso.size()), iso.data());
    }
    gl_.ActiveTexture(GL_TEXTURE0 + table_unit);
    gl_.BindTexture(GL_TEXTURE_BUFFER, table_.texture);
    gl_.ActiveTexture(GL_TEXTURE0 + opaque_count_unit);
    gl_.BindTexture(GL_TEXTURE_BUFFER, opaque_count_.texture);
    gl_.BindImageTexture(0, ranges_texture_, 0, GL_TRUE, 0, GL_READ_ONLY, GL_RGBA32F);
    gl_.BindImageTexture(1, cell_radius_[0], 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R8UI);
    const GLuint groups[3] = {GLuint(cell_dims_.x + 3) / 4, GLuint(cell_dims_.y + 3) / 4, GLuint(cell_dims_.z + 3) / 4};
    gl_.DispatchCompute(groups[0], groups[1], groups[2]);
    // The distance map, by Jacobi steps between the two buffers: a radius grows by at most one cell per step, so
    // the largest grid dimension plus one steps reach the fixed point (radii are capped at 255 anyway).
    gl_.UseProgram(distance_program_->id());
    const int steps = std::min(std::max({cell_dims_.x, cell_dims_.y, cell_dims_.z}) + 1, 256);
    final_radius_ = 0;
    for (int step = 0; step < steps; ++step) {
        gl_.MemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        gl_.BindImageTexture(0, cell_radius_[final_radius_], 0, GL_TRUE, 0, GL_READ_ONLY, GL_R8UI);
        gl_.BindImageTexture(1, cell_radius_[1 - final_radius_], 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R8UI);
        gl_.DispatchCompute(groups[0], groups[1], groups[2]);
        final_radius_ = 1 - final_radius_;
    }
    gl_.MemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
    gl_.Finish();
    gl::check_error(gl_, "classifying the macrocells");
}

void Raycaster::prepare_light_volume() {
    // The base table the CPU's light volume reads too: the transfer function for one opacity unit distance.
    const double unit = scene_.transfer_function.opacity_unit_distance;
    if (const auto& base_2d = tables_->base_table_2d()) {
        const ClassificationTable2D& table = *base_2d;
        light_volume_->set_table(gl::table_2d_entries(table), table.value_mapping(), table.gradient_mapping(),
                                 int(table.value_entries()), unit, nullptr);
    } else {
        const ClassificationTable& table = *tables_->base_table_1d();
        std::vector<glm::vec4> entries(table.size());
        for (std::size_t n = 0; n < entries.size(); ++n)
            entries[n] = table.entry(n);
        light_volume_->set_table(entries, table.index_mapping(), {}, 0, unit,
                                 tables_->gradient_opacity_table() ? &*tables_->gradient_opacity_table() : nullptr);
    }
    if (shadow_light_) {
        // A fixed light: swept once here (and again for new transfer functions), as the CPU sweeps it at set-up.
        const auto start = Clock::now();
        bind_volume_textures();
        light_volume_->build(*shadow_light_, value_unit, gradient_unit, base_table_unit, gradient_opacity_unit);
        gl_.Finish();
        light_volume_seconds_ = seconds_since(start);
    }
}

void Raycaster::set_transfer_functions(const TransferFunction1D& function,
                                       const std::optional<TransferFunction2D>& function_2d,
                                       const std::optional<GradientOpacity>& gradient_opacity) {
    context_.make_current();
    Scene edited = scene_;
    edited.transfer_function = function;
    edited.transfer_function_2d = function_2d;
    edited.gradient_opacity = gradient_opacity;
    plan_ = make_render_plan(edited);
    scene_ = std::move(edited);
    const auto start = Clock::now();
    tables_->set_transfer_functions(function, function_2d, gradient_opacity);
    upload_tables();
    if (sampling_.empty_space_skipping) classify_macrocells();
    if (light_volume_) prepare_light_volume();
    gl_.Finish();
    gl::check_error(gl_, "uploading the transfer function");
    classify_seconds_ = seconds_since(start);
}

Image Raycaster::render(const Camera& camera, const ImageSettings& settings, RenderStats* stats) {
    // Validates the camera like the CPU path, and marches in the volume's frame as it does.
    const CameraRays rays = CameraRays(camera, settings.width, settings.height).in_frame_of(*volume_);
    const glm::dvec3 forward = rays.view_direction();
    // Mesa's llvmpipe stops any shader loop after 65535 iterations (gallivm's loop limiter), which would end a
    // longer ray's march early and darken the image without a word: measured, a 9^3 constant volume at step 1e-4
    // took 65531 samples per ray of 80000 (docs/gl-backend.md). Refused instead, from the longest chord a ray of
    // this camera can have: an orthographic one's is the box's thickness along the view, min extent_i / |d_i|.
    if (gl_renderer_.find("llvmpipe") != std::string::npos) {
        const glm::dvec3 extent = volume_->bounds_max() - volume_->bounds_min();
        double longest = glm::length(extent);
        if (rays.projection() == Projection::orthographic)
            for (int axis = 0; axis < 3; ++axis)
                if (forward[axis] != 0.0) longest = std::min(longest, extent[axis] / std::abs(forward[axis]));
        constexpr double llvmpipe_loop_limit = 65535.0;
        if (longest / step_world_ + 2.0 > llvmpipe_loop_limit)
            throw Error("sampling.step: " + (std::ostringstream() << std::setprecision(6) << step_voxels_).str() +
                        " voxels would take more than 65535 samples on a ray of this view, the most a shader loop "
                        "runs on " +
                        gl_renderer_ + " (use a larger step, or renderer cpu)");
    }
    context_.make_current();
    const auto start = Clock::now();
    if (light_volume_ && !shadow_light_) {
        // A headlight's light volume moves with the camera: swept every frame, along the view (as on the CPU).
        const auto light_start = Clock::now();
        bind_volume_textures();
        light_volume_->build(-forward, value_unit, gradient_unit, base_table_unit, gradient_opacity_unit);
        gl_.Finish();  // so that the stage's seconds are the sweep's
        light_volume_seconds_ = seconds_since(light_start);
    }
    target_->bind(settings.width, settings.height, options_.framebuffer, scratch_unit);
    gl_.Disable(GL_DEPTH_TEST);
    gl_.Disable(GL_CULL_FACE);
    gl_.Disable(GL_BLEND);  // the shader composites the background itself
    gl_.Disable(GL_MULTISAMPLE);

    const std::size_t counter_count = std::size_t(settings.height) * counters_per_row;
    gl_.BindBuffer(GL_SHADER_STORAGE_BUFFER, counters_);
    gl_.BufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(counter_count * sizeof(std::uint32_t)), nullptr,
                   GL_STREAM_READ);
    const std::uint32_t zero = 0;
    gl_.ClearBufferData(GL_SHADER_STORAGE_BUFFER, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    gl_.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, counters_);

    const gl::Program& program = *program_;
    gl_.UseProgram(program.id());
    // The rays of CameraRays (src/core/camera.cpp), in world units relative to the volume's origin so that a
    // volume far from the world origin keeps float precision.
    const glm::dvec3 origin = volume_->origin();
    const bool perspective = camera.projection == Projection::perspective;
    const glm::vec3 eye(rays.position() - origin), right(rays.right()), down(rays.down());
    const glm::vec3 spacing(volume_->spacing()), forward_f(forward), background(settings.background);
    gl_.Uniform2i(program.uniform("image_size"), settings.width, settings.height);
    gl_.Uniform1i(program.uniform("perspective"), perspective ? 1 : 0);
    gl_.Uniform3fv(program.uniform("eye"), 1, &eye.x);
    gl_.Uniform3fv(program.uniform("forward"), 1, &forward_f.x);
    gl_.Uniform3fv(program.uniform("right"), 1, &right.x);
    gl_.Uniform3fv(program.uniform("down"), 1, &down.x);
    gl_.Uniform3fv(program.uniform("spacing"), 1, &spacing.x);
    gl_.Uniform3fv(program.uniform("background"), 1, &background.x);
    gl_.Uniform1f(program.uniform("step_world"), float(step_world_));
    // A threshold of 1 switches termination off (the CPU's convention): opacity never reaches 2.
    gl_.Uniform1f(program.uniform("termination"), termination_threshold(sampling_.early_termination));
    gl_.Uniform1i(program.uniform("jitter"), sampling_.jitter ? 1 : 0);
    gl_.Uniform1i(program.uniform("cell_size"), cell_size);
    gl_.Uniform1i(program.uniform("skipping"), sampling_.empty_space_skipping ? 1 : 0);
    gl_.Uniform3f(program.uniform("value_index"), value_index_.minimum, value_index_.scale, value_index_.last);
    gl_.Uniform3f(program.uniform("gradient_index"), gradient_index_.minimum, gradient_index_.scale,
                  gradient_index_.last);
    gl_.Uniform1i(program.uniform("value_entries"), value_entries_);
    gl::set_cut_uniforms(gl_, program, index_space_half_spaces(scene_.cut, *volume_));
    if (blend_mode_define(scene_.optics)) {
        const glm::dvec2 average = scene_.average_range
                                       ? glm::dvec2(scene_.average_range->low, scene_.average_range->high)
                                       : glm::dvec2(-3.4e38, 3.4e38);
        gl_.Uniform2f(program.uniform("average_range"), float(average.x), float(average.y));
        gl_.Uniform1f(program.uniform("opacity_unit"), float(scene_.transfer_function.opacity_unit_distance));
        std::vector<float> iso(scene_.isosurfaces.values.begin(), scene_.isosurfaces.values.end());
        gl_.Uniform1i(program.uniform("iso_count"), GLint(iso.size()));
        if (!iso.empty()) gl_.Uniform1fv(program.uniform("iso_values"), GLsizei(iso.size()), iso.data());
    }
    if (shading_) gl::set_phong_uniforms(gl_, program, *shading_, forward);
    const bool preintegrated = classification_ == Classification::preintegrated;
    gl_.Uniform1i(program.uniform("value_texture"), value_unit);
    gl_.Uniform1i(program.uniform("gradient_texture"), gradient_unit);
    if (preintegrated) preintegration_->bind(program, preintegration_integrals_unit, preintegration_correction_unit);
    else gl_.Uniform1i(program.uniform(scene_.transfer_function_2d ? "table_2d" : "table_1d"), table_unit);
    gl_.Uniform1i(program.uniform("cell_radius"), cell_radius_unit);
    if (const auto& factors = tables_->gradient_opacity_table()) {
        const TableIndex index = factors->index_mapping();
        gl_.Uniform1i(program.uniform("gradient_opacity_table"), gradient_opacity_unit);
        gl_.Uniform3f(program.uniform("gradient_opacity_index"), index.minimum, index.scale, index.last);
    }
    if (light_volume_) {
        gl_.Uniform1i(program.uniform("light_volume"), light_volume_unit);
        const glm::dvec3 inverse_cell_spacing = 1.0 / light_volume_->cell_spacing();
        gl_.Uniform3f(program.uniform("inverse_cell_spacing"), float(inverse_cell_spacing.x),
                      float(inverse_cell_spacing.y), float(inverse_cell_spacing.z));
        gl_.ActiveTexture(GL_TEXTURE0 + light_volume_unit);
        gl_.BindTexture(GL_TEXTURE_3D, light_volume_->texture());
    }
    // Every sampler's texture, bound each frame: nothing else may have left another texture on its unit.
    const std::pair<GLint, std::pair<GLenum, GLuint>> textures[] = {
        {value_unit, {GL_TEXTURE_3D, value_texture_}},
        {gradient_unit, {GL_TEXTURE_3D, gradient_texture_}},
        {table_unit, {GL_TEXTURE_BUFFER, table_.texture}},
        {gradient_opacity_unit, {GL_TEXTURE_BUFFER, gradient_opacity_.texture}},
        {cell_radius_unit, {GL_TEXTURE_3D, cell_radius_[final_radius_]}}};
    for (const auto& [unit, texture] : textures) {
        gl_.ActiveTexture(GL_TEXTURE0 + unit);
        gl_.BindTexture(texture.first, texture.second);
    }
    gl_.BindVertexArray(vertex_array_);
    gl_.DrawArrays(GL_TRIANGLES, 0, 3);
    const Image image = target_->read();
    std::vector<std::uint32_t> counters(counter_count);
    gl_.MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    gl_.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, GLsizeiptr(counter_count * sizeof(std::uint32_t)),
                         counters.data());
    gl::check_error(gl_, "rendering");
    const double seconds = seconds_since(start);

    if (stats) {
        *stats = RenderStats{};
        stats->seconds = seconds;
        stats->setup_seconds = upload_seconds_ + classify_seconds_ + (shadow_light_ ? light_volume_seconds_ : 0.0);
        stats->setup.macrocells = classify_seconds_;
        stats->threads = 1;
        for (std::size_t row = 0; row < counter_count; row += counters_per_row) {
            stats->samples += counters[row] + (std::uint64_t(counters[row + 1]) << 32);
            stats->samples_skipped += counters[row + 2] + (std::uint64_t(counters[row + 3]) << 32);
            stats->rays += counters[row + 4];
            stats->rays_terminated_early += counters[row + 5];
        }
        // The light volume as the CPU reports it: built at set-up for a fixed light, per frame for a headlight.
        if (light_volume_)
            stats->stages.push_back({"light_volume", light_volume_seconds_, light_volume_->bytes(), !shadow_light_});
        stats->gl = gl::frame_stats({context_, gl_renderer_, gl_version_, upload_seconds_, variant_,
                                     options_.framebuffer, target_->non_finite_channels()});
    }
    return image;
}

}  // namespace

std::unique_ptr<GlRendererState> gl::make_raycaster(const Scene& scene, GlContext& context) {
    return std::make_unique<Raycaster>(scene, context);
}

}  // namespace volren
