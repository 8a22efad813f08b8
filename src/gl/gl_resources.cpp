#include "gl_resources.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

#include <volren/core/error.h>

#include "gl_program.h"

namespace volren::gl {

namespace {
GLADapiproc load_procedure(void* context, const char* name) {
    return reinterpret_cast<GLADapiproc>(static_cast<GlContext*>(context)->procedure(name));
}
}  // namespace

GladGLContext load_functions(GlContext& context, const std::string& renderer_name) {
    context.make_current();
    GladGLContext gl{};
    const int version = gladLoadGLContextUserPtr(&gl, load_procedure, &context);
    if (!version)
        throw Error(renderer_name + ": cannot load OpenGL functions from the " + context.description() + " context");
    if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 45)
        throw Error(renderer_name + ": the context gives OpenGL " + std::to_string(GLAD_VERSION_MAJOR(version)) + "." +
                    std::to_string(GLAD_VERSION_MINOR(version)) + ", 4.5 is needed");
    return gl;
}

void check_error(const GladGLContext& gl, const char* what) {
    const GLenum error = gl.GetError();
    if (error == GL_OUT_OF_MEMORY) throw Error(std::string("gl: out of GPU memory while ") + what);
    if (error != GL_NO_ERROR) throw Error(std::string("gl: error ") + std::to_string(error) + " while " + what);
}

GLuint make_texture(const GladGLContext& gl, GLenum target, GLint filter) {
    GLuint texture = 0;
    gl.GenTextures(1, &texture);
    gl.BindTexture(target, texture);
    gl.TexParameteri(target, GL_TEXTURE_MIN_FILTER, filter);
    gl.TexParameteri(target, GL_TEXTURE_MAG_FILTER, filter);
    gl.TexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    return texture;
}

void fill_buffer_texture(const GladGLContext& gl, BufferTexture& target, GLenum internal_format, const void* data,
                         std::size_t bytes, GLint unit) {
    if (!target.buffer) gl.GenBuffers(1, &target.buffer);
    gl.BindBuffer(GL_TEXTURE_BUFFER, target.buffer);
    gl.BufferData(GL_TEXTURE_BUFFER, GLsizeiptr(bytes), data, GL_STATIC_DRAW);
    gl.ActiveTexture(GL_TEXTURE0 + unit);
    if (!target.texture) gl.GenTextures(1, &target.texture);
    gl.BindTexture(GL_TEXTURE_BUFFER, target.texture);
    gl.TexBuffer(GL_TEXTURE_BUFFER, internal_format, target.buffer);
    gl.BindBuffer(GL_TEXTURE_BUFFER, 0);
}

void delete_buffer_texture(const GladGLContext& gl, BufferTexture& target) {
    if (target.texture && gl.DeleteTextures) gl.DeleteTextures(1, &target.texture);
    if (target.buffer && gl.DeleteBuffers) gl.DeleteBuffers(1, &target.buffer);
    target = {};
}

std::vector<float> float_values(const Volume& volume) {
    std::vector<float> values(volume.voxel_count());
    for (std::size_t n = 0; n < values.size(); ++n)
        values[n] = static_cast<float>(volume.value(n));
    return values;
}

std::vector<glm::vec4> preintegration_entries(const PreintegrationTable& table) {
    const std::size_t n = table.resolution();
    std::vector<glm::vec4> entries(n * n);
    for (std::size_t back = 0; back < n; ++back)
        for (std::size_t front = 0; front < n; ++front)
            entries[front + n * back] = table.entry(front, back);
    return entries;
}

std::vector<glm::vec4> table_2d_entries(const ClassificationTable2D& table) {
    const std::size_t nv = table.value_entries(), ng = table.gradient_entries();
    std::vector<glm::vec4> entries(nv * ng);
    for (std::size_t g = 0; g < ng; ++g)
        for (std::size_t v = 0; v < nv; ++v) {
            // The value and gradient magnitude entry (v, g) stands for: lookup() lands on it exactly.
            const double value =
                table.value_min() + (table.value_max() - table.value_min()) * double(v) / double(nv - 1);
            const double gradient = table.gradient_max() * double(g) / double(ng - 1);
            entries[v + nv * g] = table.lookup(static_cast<float>(value), static_cast<float>(gradient));
        }
    return entries;
}

void set_cut_uniforms(const GladGLContext& gl, const Program& program, const std::vector<HalfSpace>& half_spaces,
                      const std::optional<glm::dvec3>& texture_dims) {
    // 6 crop faces + max_clip_planes: the size of cut.glsl's array.
    constexpr std::size_t capacity = 6 + max_clip_planes;
    if (half_spaces.size() > capacity) throw Error("gl: more than 12 cut half-spaces");
    std::vector<glm::vec4> values;
    for (const HalfSpace& h : half_spaces) {
        if (!texture_dims) {
            values.emplace_back(glm::vec3(h.normal), float(h.offset));
            continue;
        }
        // n . (N t - 0.5) + c = (n N) . t + (c - 0.5 (n.x + n.y + n.z)).
        const glm::dvec3 normal = h.normal * *texture_dims;
        values.emplace_back(glm::vec3(normal), float(h.offset - 0.5 * (h.normal.x + h.normal.y + h.normal.z)));
    }
    gl.Uniform1i(program.uniform("cut_count"), GLint(values.size()));
    if (!values.empty()) gl.Uniform4fv(program.uniform("cut_half_spaces"), GLsizei(values.size()), &values[0].x);
}

void set_phong_uniforms(const GladGLContext& gl, const Program& program, const PhongShading& shading,
                        const glm::dvec3& forward) {
    const glm::vec3 to_viewer(-forward);
    const glm::vec3 to_light = shading.headlight ? to_viewer : glm::vec3(shading.light_direction);
    const glm::vec3 sum = to_light + to_viewer;
    // A light exactly behind the surface from the viewer has no half vector; any unit vector then gives 0.
    const glm::vec3 halfway = glm::dot(sum, sum) > 0.0f ? glm::normalize(sum) : to_viewer;
    gl.Uniform4f(program.uniform("phong"), float(shading.ambient), float(shading.diffuse), float(shading.specular),
                 float(shading.shininess));
    gl.Uniform3f(program.uniform("to_light"), to_light.x, to_light.y, to_light.z);
    gl.Uniform3f(program.uniform("to_viewer"), to_viewer.x, to_viewer.y, to_viewer.z);
    gl.Uniform3f(program.uniform("halfway"), halfway.x, halfway.y, halfway.z);
}

RenderTarget::~RenderTarget() {
    if (!gl_.DeleteTextures) return;
    if (colour_texture_) gl_.DeleteTextures(1, &colour_texture_);
    if (framebuffer_) gl_.DeleteFramebuffers(1, &framebuffer_);
}

void RenderTarget::bind(int width, int height, GlOptions::Framebuffer format, GLint texture_unit) {
    if (!framebuffer_ || width != width_ || height != height_ || format != format_) {
        if (colour_texture_) gl_.DeleteTextures(1, &colour_texture_);
        if (!framebuffer_) gl_.GenFramebuffers(1, &framebuffer_);
        gl_.ActiveTexture(GL_TEXTURE0 + texture_unit);
        gl_.GenTextures(1, &colour_texture_);
        gl_.BindTexture(GL_TEXTURE_2D, colour_texture_);
        const GLenum internal_format = format == GlOptions::Framebuffer::rgba8     ? GL_RGBA8
                                       : format == GlOptions::Framebuffer::rgba16f ? GL_RGBA16F
                                                                                   : GL_RGBA32F;
        gl_.TexStorage2D(GL_TEXTURE_2D, 1, internal_format, width, height);
        gl_.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
        gl_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour_texture_, 0);
        if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw Error("gl: the " + std::string(to_string(format)) + " framebuffer of " + std::to_string(width) + "x" +
                        std::to_string(height) + " is incomplete");
        width_ = width;
        height_ = height;
        format_ = format;
    }
    gl_.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    gl_.Viewport(0, 0, width, height);
}

std::vector<glm::vec4> RenderTarget::read_pixels() const {
    std::vector<glm::vec4> rows(std::size_t(width_) * std::size_t(height_));
    gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl_.ReadPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT, rows.data());
    // GL rows run bottom-up; the image's row 0 is the top.
    std::vector<glm::vec4> pixels(rows.size());
    for (int y = 0; y < height_; ++y)
        std::copy_n(rows.begin() + std::ptrdiff_t(height_ - 1 - y) * width_, width_,
                    pixels.begin() + std::ptrdiff_t(y) * width_);
    non_finite_channels_ = 0;
    for (const glm::vec4& pixel : pixels)
        for (int c = 0; c < 4; ++c)
            non_finite_channels_ += !std::isfinite(pixel[c]);
    return pixels;
}

Image RenderTarget::to_image(std::vector<glm::vec4> pixels) const {
    Image image(width_, height_);
    for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x) {
            glm::vec4 pixel = pixels[std::size_t(y) * std::size_t(width_) + std::size_t(x)];
            for (int c = 0; c < 4; ++c)
                pixel[c] = std::isfinite(pixel[c]) ? std::clamp(pixel[c], 0.0f, 1.0f) : 0.0f;
            image.at(x, y) = pixel;
        }
    return image;
}

GlFrameStats frame_stats(const GlFrameFacts& facts) {
    GlFrameStats stats;
    stats.framebuffer = std::string(to_string(facts.framebuffer));
    stats.context = facts.context.description();
    stats.gl_renderer = facts.gl_renderer;
    stats.gl_version = facts.gl_version;
    stats.upload_seconds = facts.upload_seconds;
    stats.variant = facts.variant;
    stats.non_finite_channels = facts.non_finite_channels;
    return stats;
}

void require_buffer_texels(const GladGLContext& gl, std::size_t texels, const std::string& key) {
    GLint limit = 65536;  // the least GL 4.5 guarantees
    gl.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &limit);
    if (texels > static_cast<std::size_t>(limit))
        throw Error(key + ": a table of " + std::to_string(texels) + " entries exceeds GL_MAX_TEXTURE_BUFFER_SIZE " +
                    std::to_string(limit));
}

std::size_t table_texels(const Scene& scene, const VolumeStatistics& statistics, bool integer_data) {
    if (scene.classification == Classification::preintegrated)
        return scene.preintegration.resolution * scene.preintegration.resolution;
    return ClassificationTable::recommended_entries(statistics.min, statistics.max, integer_data);
}

}  // namespace volren::gl
