#pragma once
// Internal: compiling and linking the embedded shaders with a #define preamble.

#include <string>
#include <string_view>
#include <vector>

#include <glad/gl.h>

namespace volren::gl {

/// The text of an embedded shader (shaders/NAME), generated at build time.
std::string_view shader_source(std::string_view name);

struct ShaderDefine {
    std::string name;
    int value;
};

/// A linked program. Throws volren::Error with the GL info log when compiling or linking fails.
class Program {
public:
    /// The fragment stage is the files concatenated in order (shared functions first, e.g. phong.glsl).
    Program(const GladGLContext& gl, std::string_view vertex_file, const std::vector<std::string_view>& fragment_files,
            const std::vector<ShaderDefine>& defines);
    /// A compute program (glray's macrocell passes, the light volume): the files concatenated in order.
    Program(const GladGLContext& gl, const std::vector<std::string_view>& compute_files,
            const std::vector<ShaderDefine>& defines);
    ~Program();
    Program(const Program&) = delete;
    Program& operator=(const Program&) = delete;

    GLuint id() const { return program_; }
    GLint uniform(const char* name) const { return gl_.GetUniformLocation(program_, name); }

private:
    void link(const std::vector<GLuint>& shaders, const std::string& what);
    const GladGLContext& gl_;
    GLuint program_ = 0;
};

}  // namespace volren::gl
