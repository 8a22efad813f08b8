# Writes OUTPUT: a C++ file defining volren::gl::shader_source(name) for each file in SHADERS.
# Each source is kept verbatim in a raw string; GLSL error lines then match the file's lines (the program adds a
# #line 1 after its #define preamble).
string(REPLACE "|" ";" SHADERS "${SHADERS}")
set(body "// Generated from shaders/*.glsl by src/gl/embed_shaders.cmake; do not edit.\n#include <string_view>\n#include <stdexcept>\n#include <string>\nnamespace volren::gl {\nstd::string_view shader_source(std::string_view name) {\n")
foreach(file ${SHADERS})
  get_filename_component(name ${file} NAME)
  file(READ ${file} text)
  string(APPEND body "    if (name == \"${name}\") return R\"volren_glsl(${text})volren_glsl\";\n")
endforeach()
string(APPEND body "    throw std::invalid_argument(\"no embedded shader \" + std::string(name));\n}\n} // namespace volren::gl\n")
file(WRITE ${OUTPUT}.tmp "${body}")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
