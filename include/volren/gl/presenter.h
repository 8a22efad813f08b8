#pragma once
// Showing images in a window's default framebuffer: the GL side of the viewer (src/viewer), kept in the GL layer
// so that only src/gl includes GL headers.

#include <memory>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include <volren/gl/context.h>
#include <volren/core/image.h>

namespace volren {

class GlPresenterState;

class GlPresenter {
public:
    /// Loads GL from the context (current on this thread) and makes the texture the image goes into.
    /// Throws volren::Error when the context does not give OpenGL 4.5.
    explicit GlPresenter(GlContext& context);
    ~GlPresenter();
    GlPresenter(const GlPresenter&) = delete;
    GlPresenter& operator=(const GlPresenter&) = delete;

    /// Binds the default framebuffer over the whole framebuffer_width x framebuffer_height, with the state a 2D
    /// overlay expects (no depth test, no blending), and clears it to colour.
    void begin_frame(int framebuffer_width, int framebuffer_height, const glm::vec3& colour);
    /// Replaces the texture with the image's RGB (linear values shown as they are, like the PNGs volren writes).
    void upload(const Image& image);
    /// The GL name of that texture (for ImGui::Image); 0 before the first upload.
    unsigned texture() const;
    /// The default framebuffer's back buffer, read back (row 0 at the top), alpha 1.
    Image read_framebuffer(int framebuffer_width, int framebuffer_height) const;
    /// A message when the context was lost (glGetGraphicsResetStatus is not GL_NO_ERROR), else nullopt.
    std::optional<std::string> context_lost() const;
    /// GL_RENDERER and GL_VERSION, for the status line.
    std::string description() const;

private:
    std::unique_ptr<GlPresenterState> state_;
};

}  // namespace volren
