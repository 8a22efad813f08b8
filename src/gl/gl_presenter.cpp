#include <volren/gl/presenter.h>

#include <vector>

#include <glad/gl.h>

#include <volren/core/error.h>

namespace volren {

namespace {
GLADapiproc load_procedure(void* context, const char* name) {
    return reinterpret_cast<GLADapiproc>(static_cast<GlContext*>(context)->procedure(name));
}
}  // namespace

class GlPresenterState {
public:
    explicit GlPresenterState(GlContext& context) {
        context.make_current();
        const int version = gladLoadGLContextUserPtr(&gl, load_procedure, &context);
        if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 45)
            throw Error("viewer: the window's context does not give OpenGL 4.5 core");
    }
    ~GlPresenterState() {
        if (texture) gl.DeleteTextures(1, &texture);
    }
    GladGLContext gl{};
    GLuint texture = 0;
};

GlPresenter::GlPresenter(GlContext& context) : state_(std::make_unique<GlPresenterState>(context)) {}
GlPresenter::~GlPresenter() = default;

void GlPresenter::begin_frame(int framebuffer_width, int framebuffer_height, const glm::vec3& colour) {
    auto& gl = state_->gl;
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    // A renderer destroyed since the last frame may leave its program current (deleted only once unbound): an
    // overlay that saves and restores the current program (ImGui's OpenGL3 backend) would then restore a name that
    // no longer exists, a GL_INVALID_VALUE the next renderer's error check reports as its own.
    gl.UseProgram(0);
    gl.BindVertexArray(0);
    gl.Viewport(0, 0, framebuffer_width, framebuffer_height);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_BLEND);
    gl.Disable(GL_SCISSOR_TEST);
    gl.ClearColor(colour.r, colour.g, colour.b, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
}

void GlPresenter::upload(const Image& image) {
    auto& gl = state_->gl;
    std::vector<float> rgb(static_cast<std::size_t>(image.width()) * image.height() * 3);
    for (std::size_t n = 0; n < image.pixels().size(); ++n)
        for (int c = 0; c < 3; ++c)
            rgb[n * 3 + c] = image.pixels()[n][c];
    if (state_->texture) gl.DeleteTextures(1, &state_->texture);
    gl.CreateTextures(GL_TEXTURE_2D, 1, &state_->texture);
    gl.TextureStorage2D(state_->texture, 1, GL_RGB32F, image.width(), image.height());
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TextureSubImage2D(state_->texture, 0, 0, 0, image.width(), image.height(), GL_RGB, GL_FLOAT, rgb.data());
    // Linear: a coarse progressive frame is stretched smoothly; a full frame drawn 1:1 samples texel centres.
    gl.TextureParameteri(state_->texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TextureParameteri(state_->texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TextureParameteri(state_->texture, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TextureParameteri(state_->texture, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

unsigned GlPresenter::texture() const {
    return state_->texture;
}

Image GlPresenter::read_framebuffer(int framebuffer_width, int framebuffer_height) const {
    auto& gl = state_->gl;
    std::vector<unsigned char> bytes(static_cast<std::size_t>(framebuffer_width) * framebuffer_height * 4);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    gl.ReadBuffer(GL_BACK);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, framebuffer_width, framebuffer_height, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
    Image image(framebuffer_width, framebuffer_height);
    for (int y = 0; y < framebuffer_height; ++y)
        for (int x = 0; x < framebuffer_width; ++x) {
            // GL's row 0 is the bottom one.
            const unsigned char* p =
                &bytes[(static_cast<std::size_t>(framebuffer_height - 1 - y) * framebuffer_width + x) * 4];
            image.at(x, y) = glm::vec4(p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, 1.0f);
        }
    return image;
}

std::optional<std::string> GlPresenter::context_lost() const {
    const GLenum status = state_->gl.GetGraphicsResetStatus();
    switch (status) {
    case GL_NO_ERROR: return std::nullopt;
    case GL_GUILTY_CONTEXT_RESET: return "the OpenGL context was lost (reset caused by this program)";
    case GL_INNOCENT_CONTEXT_RESET: return "the OpenGL context was lost (reset caused elsewhere)";
    default: return "the OpenGL context was lost (reset status " + std::to_string(status) + ")";
    }
}

std::string GlPresenter::description() const {
    const auto text = [&](GLenum name) {
        const auto* value = reinterpret_cast<const char*>(state_->gl.GetString(name));
        return std::string(value ? value : "?");
    };
    return text(GL_RENDERER) + ", OpenGL " + text(GL_VERSION);
}

}  // namespace volren
