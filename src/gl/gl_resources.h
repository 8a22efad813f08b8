#pragma once
// Internal: what the slicing renderers (slicing_renderer.h) and the raycaster (gl_raycaster.cpp) share: loading the
// GL functions of a context, GL error checks, textures, the framebuffer object rendered into and its read-back.

#include <chrono>
#include <string>
#include <vector>

#include <glad/gl.h>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <volren/core/classification_table.h>
#include <volren/core/preintegration_table.h>
#include <volren/core/transfer_function_2d.h>

#include <volren/core/image.h>
#include <volren/core/render_stats.h>
#include <volren/core/scene.h>
#include <volren/core/stopwatch.h>
#include <volren/core/volume.h>
#include <volren/gl/context.h>

namespace volren::gl {

/// Makes the context current and loads its GL 4.5 functions; throws volren::Error (prefixed by renderer_name)
/// when they cannot be loaded or the context gives an older version.
GladGLContext load_functions(GlContext& context, const std::string& renderer_name);

/// Throws volren::Error naming key when a table of texels entries would not fit a buffer texture
/// (GL_MAX_TEXTURE_BUFFER_SIZE): every renderer refuses an oversized table before building it, never clamps it.
void require_buffer_texels(const GladGLContext& gl, std::size_t texels, const std::string& key);

/// The buffer-texture entries a scene's tables need: the 1D table's (ClassificationTable::recommended_entries),
/// or the pre-integration table's resolution squared.
std::size_t table_texels(const Scene& scene, const VolumeStatistics& statistics, bool integer_data);

/// What every GL renderer reports of a frame (RenderStats::gl), beside its own figures (slices, light buffer).
struct GlFrameFacts {
    const GlContext& context;
    const std::string& gl_renderer;  ///< GL_RENDERER
    const std::string& gl_version;   ///< GL_VERSION
    double upload_seconds;
    const std::string& variant;
    GlOptions::Framebuffer framebuffer;
    int non_finite_channels;
};
GlFrameStats frame_stats(const GlFrameFacts& facts);

/// Throws volren::Error when GL reports an error (out of memory named as such), naming what was being done.
void check_error(const GladGLContext& gl, const char* what);

/// A new texture bound to target on the active unit, with the given min/mag filter and clamp-to-edge wrapping.
GLuint make_texture(const GladGLContext& gl, GLenum target, GLint filter);

/// A buffer object seen through a buffer texture (samplerBuffer / usamplerBuffer).
struct BufferTexture {
    GLuint buffer = 0, texture = 0;
};
/// Fills `target` with `bytes` of data as a buffer texture of internal_format, creating its buffer and texture on
/// first use (a refill reuses them), and leaves the texture bound on unit.
void fill_buffer_texture(const GladGLContext& gl, BufferTexture& target, GLenum internal_format, const void* data,
                         std::size_t bytes, GLint unit);
/// Deletes what `target` holds (nothing when empty, or when the context's functions are gone) and empties it.
void delete_buffer_texture(const GladGLContext& gl, BufferTexture& target);

/// The volume's values as 32-bit floats (NaN and Inf kept, so that shaders see them).
std::vector<float> float_values(const Volume& volume);

/// A pre-integration table's entries as a texture holds them: front fastest, entry (front, back) at
/// front + resolution * back.
std::vector<glm::vec4> preintegration_entries(const PreintegrationTable& table);
/// A 2D table's entries, value fastest: entry (v, g) at v + value_entries * g.
std::vector<glm::vec4> table_2d_entries(const ClassificationTable2D& table);

class Program;

/// Sets the Blinn-Phong uniforms phong (ambient, diffuse, specular, shininess), to_light, to_viewer and halfway of a
/// program in use, for a camera looking along forward: the CPU raycaster's terms (src/cpu/shading.h).
void set_phong_uniforms(const GladGLContext& gl, const Program& program, const PhongShading& shading,
                        const glm::dvec3& forward);

/// Sets cut.glsl's uniforms (cut_count, cut_half_spaces) of a program in use: the scene's cut as index-space
/// half-spaces (index_space_half_spaces), or, with texture_dims, in the texture coordinates of a texture of those
/// dims (voxel i at (i + 0.5) / n: the index is n t - 0.5).
void set_cut_uniforms(const GladGLContext& gl, const Program& program, const std::vector<HalfSpace>& half_spaces,
                      const std::optional<glm::dvec3>& texture_dims = std::nullopt);

/// A colour-only framebuffer object of the scene's precision, resized on demand, read back into an Image.
class RenderTarget {
public:
    explicit RenderTarget(const GladGLContext& gl) : gl_(gl) {}
    ~RenderTarget();
    RenderTarget(const RenderTarget&) = delete;
    RenderTarget& operator=(const RenderTarget&) = delete;

    /// Binds the target as the draw framebuffer with the viewport covering it (re)creating it at this size.
    /// texture_unit is used (and left bound) while creating the colour texture.
    void bind(int width, int height, GlOptions::Framebuffer format, GLint texture_unit);
    /// Binds the target (bound before at its present size) as the draw framebuffer again, with its viewport.
    void rebind() const {
        gl_.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
        gl_.Viewport(0, 0, width_, height_);
    }
    /// The target's pixels, top row first; non-finite channels become 0 and the rest are clamped to [0,1].
    Image read() const { return to_image(read_pixels()); }
    /// The target's pixels as stored (unclamped), top row first.
    std::vector<glm::vec4> read_pixels() const;
    /// Channels of the last read-back that were NaN or Inf as stored (to_image turns them into 0): a shader bug.
    int non_finite_channels() const { return non_finite_channels_; }
    /// Pixels of this target's size, top row first, as an image: non-finite channels 0, the rest clamped to [0,1].
    Image to_image(std::vector<glm::vec4> pixels) const;
    /// The colour texture (0 before the first bind), for sampling what was drawn (gl3d's light buffer).
    GLuint colour_texture() const { return colour_texture_; }

private:
    const GladGLContext& gl_;
    GLuint framebuffer_ = 0, colour_texture_ = 0;
    int width_ = 0, height_ = 0;
    mutable int non_finite_channels_ = 0;
    GlOptions::Framebuffer format_ = GlOptions::Framebuffer::rgba32f;
};

}  // namespace volren::gl
