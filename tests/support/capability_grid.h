#pragma once
// Every combination of the settings the capability table (renderer_capabilities.h) judges: classification,
// filter, optical model, a 1d or 2D transfer function and shadows, on a small sphere that renders in
// milliseconds. Shared by the CPU and GL capability tests.

#include <string>
#include <vector>

#include <volren/core/scene.h>
#include <volren/core/scene_file.h>

namespace volren::test {

struct CapabilityCase {
    Classification classification;
    Filter filter;
    Optics optics;
    bool two_dimensional;
    bool shadows;
    std::string name() const {
        return std::string(to_string(classification)) + " " + std::string(to_string(filter)) + " " +
               std::string(to_string(optics)) + (two_dimensional ? " 2d" : " 1d") + (shadows ? " shadows" : "");
    }
};

inline std::vector<CapabilityCase> capability_grid() {
    std::vector<CapabilityCase> cases;
    for (Classification c :
         {Classification::pre, Classification::pre_grey, Classification::post, Classification::preintegrated})
        for (Filter f : {Filter::nearest, Filter::trilinear, Filter::tricubic_bspline, Filter::catmull_rom})
            for (Optics o :
                 {Optics::emission_absorption, Optics::absorption, Optics::emission, Optics::maximum_intensity})
                for (bool two_dimensional : {false, true})
                    for (bool shadows : {false, true})
                        cases.push_back({c, f, o, two_dimensional, shadows});
    return cases;
}

/// A 12^3 sphere, shaded, 16x16 pixels; the case's settings applied (not parsed: a scene built in code, as the
/// renderers must check for themselves).
inline Scene capability_scene(const CapabilityCase& c) {
    Scene scene = parse_scene(R"({"volume": {"generate": "sphere", "dims": [12, 12, 12]},
        "transfer_function": {"points": [{"value": 0, "alpha": 0}, {"value": 255, "rgb": [1, 0.8, 0.6], "alpha": 0.8}]},
        "shading": {}, "image": {"width": 16, "height": 16}})",
                              "");
    scene.volume = std::make_shared<const Volume>(load_scene_volume(scene.volume_source));
    scene.classification = c.classification;
    scene.filter = c.filter;
    scene.optics = c.optics;
    if (c.two_dimensional) scene.transfer_function_2d = IsovalueContours{{{128.0, {0.9, 0.6, 0.4}, 0.8, 1.5}}};
    if (c.shadows) scene.shadows = Shadows{};
    return scene;
}

}  // namespace volren::test
