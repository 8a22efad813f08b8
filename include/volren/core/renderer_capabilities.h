#pragma once
// What each renderer can render: the one list of it. The scene parser refuses a scene its renderer cannot render,
// `volren render` and `volren plan` report it, and the viewer asks it before switching renderer or applying an
// edit; the renderers' constructors only assert it (require_supported). A new setting a renderer cannot honour is
// added here once, with the key and reason every user of the list then shows.

#include <optional>
#include <string>

#include <volren/core/renderer_kind.h>

namespace volren {

struct Scene;

/// A setting of a scene that a renderer cannot honour.
struct UnsupportedSetting {
    std::string key;     ///< the scene key, e.g. "classification" or "sampling.max_error"
    std::string reason;  ///< why, naming the renderer and what to use instead
    std::string message() const { return key + ": " + reason; }
};

/// The first setting of the scene that the renderer cannot render; nullopt when it can. First the combinations
/// that no renderer can render (maximum_intensity with pre-classification, shadows without emission, ...), then
/// those of this renderer, then (once scene.volume is loaded) a step too small for the volume. Limits that need
/// a GL context (a texture size) are the renderer's to refuse when it is made.
std::optional<UnsupportedSetting> unsupported_setting(const Scene& scene, RendererKind kind);

/// Throws volren::Error with UnsupportedSetting::message() when unsupported_setting finds one.
void require_supported(const Scene& scene, RendererKind kind);

}  // namespace volren
