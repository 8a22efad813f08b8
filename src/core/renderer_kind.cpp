#include <volren/core/renderer_kind.h>

namespace volren {

std::string_view to_string(RendererKind kind) {
    switch (kind) {
    case RendererKind::cpu: return "cpu";
    case RendererKind::gl2d: return "gl2d";
    case RendererKind::gl3d: return "gl3d";
    case RendererKind::glray: return "glray";
    }
    return "unknown";
}

std::optional<RendererKind> parse_renderer_kind(std::string_view name) {
    for (RendererKind kind : all_renderer_kinds)
        if (name == to_string(kind)) return kind;
    return std::nullopt;
}

}  // namespace volren
