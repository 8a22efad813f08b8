#pragma once
// Which renderer draws a scene ("renderer" in the scene file).

#include <array>
#include <optional>
#include <string_view>

namespace volren {

enum class RendererKind {
    cpu,    ///< the CPU raycaster (include/volren/cpu/raycaster.h)
    gl2d,   ///< OpenGL: axis-aligned 2D slice stacks (include/volren/gl/renderer.h)
    gl3d,   ///< OpenGL: view-aligned slices of a 3D texture, half-angle slices with shadows
    glray,  ///< OpenGL: a single-pass GLSL raycaster
};

inline constexpr std::array<RendererKind, 4> all_renderer_kinds{RendererKind::cpu, RendererKind::gl2d,
                                                                RendererKind::gl3d, RendererKind::glray};

std::string_view to_string(RendererKind kind);
std::optional<RendererKind> parse_renderer_kind(std::string_view name);
/// Whether the renderer needs an OpenGL context.
constexpr bool needs_gl_context(RendererKind kind) {
    return kind != RendererKind::cpu;
}

}  // namespace volren
