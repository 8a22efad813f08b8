#include <volren/core/render_settings.h>

namespace volren {

std::string_view to_string(Classification classification) {
    switch (classification) {
    case Classification::pre: return "pre";
    case Classification::pre_grey: return "pre_grey";
    case Classification::post: return "post";
    case Classification::preintegrated: return "preintegrated";
    }
    return "unknown";
}

std::string_view to_string(Filter filter) {
    switch (filter) {
    case Filter::nearest: return "nearest";
    case Filter::trilinear: return "trilinear";
    case Filter::tricubic_bspline: return "tricubic_bspline";
    case Filter::catmull_rom: return "catmull_rom";
    }
    return "unknown";
}

std::string_view to_string(GlOptions::Framebuffer framebuffer) {
    switch (framebuffer) {
    case GlOptions::Framebuffer::rgba8: return "rgba8";
    case GlOptions::Framebuffer::rgba16f: return "rgba16f";
    case GlOptions::Framebuffer::rgba32f: return "rgba32f";
    }
    return "unknown";
}

std::string_view to_string(Optics optics) {
    switch (optics) {
    case Optics::emission_absorption: return "emission_absorption";
    case Optics::absorption: return "absorption";
    case Optics::emission: return "emission";
    case Optics::maximum_intensity: return "maximum_intensity";
    case Optics::minimum_intensity: return "minimum_intensity";
    case Optics::average_intensity: return "average_intensity";
    case Optics::additive: return "additive";
    case Optics::isosurface: return "isosurface";
    }
    return "unknown";
}

std::string_view to_string(Shadows::Quality quality) {
    switch (quality) {
    case Shadows::Quality::high: return "high";
    case Shadows::Quality::medium: return "medium";
    case Shadows::Quality::low: return "low";
    }
    return "unknown";
}

std::optional<Optics> parse_optics(std::string_view name) {
    for (Optics o : {Optics::emission_absorption, Optics::absorption, Optics::emission, Optics::maximum_intensity,
                     Optics::minimum_intensity, Optics::average_intensity, Optics::additive, Optics::isosurface})
        if (name == to_string(o)) return o;
    return std::nullopt;
}

bool classifies_once_per_ray(Optics optics) {
    return optics == Optics::maximum_intensity || optics == Optics::minimum_intensity ||
           optics == Optics::average_intensity;
}

bool reads_unit_distance_opacity(Optics optics) {
    return classifies_once_per_ray(optics) || optics == Optics::additive || optics == Optics::isosurface;
}

std::optional<Classification> parse_classification(std::string_view name) {
    for (Classification c :
         {Classification::pre, Classification::pre_grey, Classification::post, Classification::preintegrated})
        if (name == to_string(c)) return c;
    return std::nullopt;
}

std::optional<Filter> parse_filter(std::string_view name) {
    for (Filter f : {Filter::nearest, Filter::trilinear, Filter::tricubic_bspline, Filter::catmull_rom})
        if (name == to_string(f)) return f;
    return std::nullopt;
}

}  // namespace volren
