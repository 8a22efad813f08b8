#pragma once
// Test support: a small engine-like scene (48 x 48 x 24, a TF transparent below 80) shared by the CPU tests.

#include <memory>

#include <volren/core/generators.h>
#include <volren/core/scene.h>

namespace volren::test {

inline Scene engine_scene(bool shaded, int width = 70, int height = 50) {
    Scene scene;
    GeneratorOptions options;
    options.dims = {48, 48, 24};
    scene.volume = std::make_shared<const Volume>(generate("engine_like", options));
    scene.transfer_function.points = {
        {0, {0, 0, 0}, 0}, {80, {0.8, 0.5, 0.3}, 0.0}, {120, {0.8, 0.5, 0.3}, 0.3}, {200, {1, 1, 0.9}, 0.9}};
    if (shaded) scene.shading = PhongShading{};
    scene.image = {width, height, {0, 0, 0}};
    scene.camera = OrbitView{35.0, 25.0, 1.2};
    return scene;
}

}  // namespace volren::test
