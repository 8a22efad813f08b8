#include "gl_program.h"

#include <volren/error.h>

namespace volren::gl {

namespace {

GLuint compile(const GladGLContext& gl, GLenum stage, std::string_view file, const std::vector<ShaderDefine>& defines) {
    std::string text = "#version 450 core\n";
    for (const ShaderDefine& define : defines) text += "#define " + define.name + " " + std::to_string(define.value) + "\n";
    // Error lines then count from the file's first line.
    text += "#line 1\n";
    text += shader_source(file);
    const GLuint shader = gl.CreateShader(stage);
    const char* source = text.c_str();
    gl.ShaderSource(shader, 1, &source, nullptr);
    gl.CompileShader(shader);
    GLint ok = GL_FALSE;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        gl.GetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
        std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
        gl.GetShaderInfoLog(shader, length, nullptr, log.data());
        gl.DeleteShader(shader);
        for (char& c : log)
            if (c == '\n') c = ' ';
        throw Error("gl: shader " + std::string(file) + " does not compile: " + log.c_str());
    }
    return shader;
}

} // namespace

Program::Program(const GladGLContext& gl, std::string_view vertex_file, std::string_view fragment_file,
                 const std::vector<ShaderDefine>& defines)
    : gl_(gl) {
    const GLuint vertex = compile(gl, GL_VERTEX_SHADER, vertex_file, defines);
    GLuint fragment = 0;
    try {
        fragment = compile(gl, GL_FRAGMENT_SHADER, fragment_file, defines);
    } catch (...) {
        gl.DeleteShader(vertex);
        throw;
    }
    program_ = gl.CreateProgram();
    gl.AttachShader(program_, vertex);
    gl.AttachShader(program_, fragment);
    gl.LinkProgram(program_);
    gl.DeleteShader(vertex);
    gl.DeleteShader(fragment);
    GLint ok = GL_FALSE;
    gl.GetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        gl.GetProgramiv(program_, GL_INFO_LOG_LENGTH, &length);
        std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
        gl.GetProgramInfoLog(program_, length, nullptr, log.data());
        gl.DeleteProgram(program_);
        for (char& c : log)
            if (c == '\n') c = ' ';
        throw Error("gl: shaders " + std::string(vertex_file) + " + " + std::string(fragment_file) +
                    " do not link: " + log.c_str());
    }
}

Program::~Program() {
    if (program_) gl_.DeleteProgram(program_);
}

} // namespace volren::gl
