#include <volren/core/renderer.h>

#include <string>

#include <volren/core/error.h>

namespace volren {

void require_same_transfer_function_kind(bool had_2d, bool had_gradient_opacity,
                                         const std::optional<TransferFunction2D>& function_2d,
                                         const std::optional<GradientOpacity>& gradient_opacity, RendererKind kind) {
    if (function_2d.has_value() != had_2d)
        throw Error(std::string("transfer_function: cannot change from a ") + (had_2d ? "2D" : "1d") +
                    " function to a " + (function_2d ? "2D" : "1d") + " one in renderer " +
                    std::string(to_string(kind)) + " (make a new renderer)");
    if (gradient_opacity.has_value() != had_gradient_opacity)
        throw Error(std::string("gradient_opacity: cannot be ") + (had_gradient_opacity ? "removed from" : "added to") +
                    " renderer " + std::string(to_string(kind)) + " (make a new renderer)");
}

}  // namespace volren
