// A downstream program: generate a sphere, render it with the CPU raycaster, write a PNG.
#include <cstdio>
#include <memory>

#include <volren/core/generators.h>
#include <volren/cpu/raycaster.h>

int main(int argc, char** argv) {
    volren::Scene scene;
    scene.volume = std::make_shared<const volren::Volume>(volren::generate("sphere", {.dims = {32, 32, 32}}));
    scene.transfer_function.points = {{0, {1, 1, 1}, 0}, {255, {1, 0.6, 0.2}, 0.8}};
    scene.image = {64, 64, {0, 0, 0}};
    volren::RenderStats stats;
    const volren::Image image = volren::render_cpu(scene, {}, &stats);
    volren::write_image(image, argc > 1 ? argv[1] : "sphere.png");
    std::printf("rendered %dx%d, %llu rays\n", image.width(), image.height(),
                static_cast<unsigned long long>(stats.rays));
}
