#include "gl_program.h"

#include <volren/core/error.h>
#include <volren/core/preintegration_table.h>
#include <volren/core/ray_sampling.h>

#include "shader_constants.h"

namespace volren::gl {

std::vector<ShaderDefine> shader_constants() {
    return {{"PREINTEGRATION_PIECES", PreintegrationTable::segment_pieces},
            {"MACROCELL_SIZE", macrocell_size},
            {"COUNTERS_PER_ROW", raycast_counters_per_row}};
}

namespace {

GLuint compile(const GladGLContext& gl, GLenum stage, const std::vector<std::string_view>& files,
               const std::vector<ShaderDefine>& defines) {
    std::string text = "#version 450 core\n";
    for (const ShaderDefine& define : shader_constants())
        text += "#define " + define.name + " " + std::to_string(define.value) + "\n";
    for (const ShaderDefine& define : defines)
        text += "#define " + define.name + " " + std::to_string(define.value) + "\n";
    // Error lines then count from each file's first line, with the file's position in the list as the source
    // string number ("1:23" is line 23 of the second file).
    std::string file;
    for (std::size_t n = 0; n < files.size(); ++n) {
        text += "#line 1 " + std::to_string(n) + "\n";
        text += shader_source(files[n]);
        text += "\n";
        if (n) file += '+';
        file += files[n];
    }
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

}  // namespace

Program::Program(const GladGLContext& gl, std::string_view vertex_file,
                 const std::vector<std::string_view>& fragment_files, const std::vector<ShaderDefine>& defines)
    : gl_(gl) {
    const GLuint vertex = compile(gl, GL_VERTEX_SHADER, {vertex_file}, defines);
    GLuint fragment = 0;
    try {
        fragment = compile(gl, GL_FRAGMENT_SHADER, fragment_files, defines);
    } catch (...) {
        gl.DeleteShader(vertex);
        throw;
    }
    std::string names;
    for (std::string_view file : fragment_files)
        names += " + " + std::string(file);
    link({vertex, fragment}, "shaders " + std::string(vertex_file) + names + " do not");
}

Program::Program(const GladGLContext& gl, const std::vector<std::string_view>& compute_files,
                 const std::vector<ShaderDefine>& defines)
    : gl_(gl) {
    std::string names;
    for (std::string_view file : compute_files)
        names += (names.empty() ? "" : " + ") + std::string(file);
    link({compile(gl, GL_COMPUTE_SHADER, compute_files, defines)}, "shader " + names + " does not");
}

void Program::link(const std::vector<GLuint>& shaders, const std::string& what) {
    program_ = gl_.CreateProgram();
    for (GLuint shader : shaders)
        gl_.AttachShader(program_, shader);
    gl_.LinkProgram(program_);
    for (GLuint shader : shaders)
        gl_.DeleteShader(shader);
    GLint ok = GL_FALSE;
    gl_.GetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        gl_.GetProgramiv(program_, GL_INFO_LOG_LENGTH, &length);
        std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
        gl_.GetProgramInfoLog(program_, length, nullptr, log.data());
        gl_.DeleteProgram(program_);
        program_ = 0;
        for (char& c : log)
            if (c == '\n') c = ' ';
        throw Error("gl: " + what + " link: " + log.c_str());
    }
}

Program::~Program() {
    if (program_) gl_.DeleteProgram(program_);
}

}  // namespace volren::gl
