// volren_peer_vtk: renders a volren scene with VTK's own volume mappers, for the side-by-side benchmark
// (bench/vtk_race.py, docs/vtk-race.md). The scene is read by volren's parser and its volume loaded or generated
// by volren, so both renderers see the same voxels; then the 1D transfer function, opacity unit distance,
// shading, filter, camera, image size, background and sample distance are translated to VTK:
//   vtkPiecewiseFunction + vtkColorTransferFunction <- the transfer function's points (same linear interpolation,
//   clamped beyond the ends as volren's); SetScalarOpacityUnitDistance <- opacity_unit_distance;
//   SetSampleDistance <- sampling.step * smallest spacing (the mapper's automatic adjustment off);
//   vtkCamera <- the resolved volren camera (parallel scale = half the view height).
// What cannot be translated (2D transfer functions, pre-classification, cubic filters) is refused with a
// one-line error rather than approximated. VTK 9.1 on Debian renders through GLX, so this runs under an X
// server (the benchmark starts Xvfb).
//
// Prints one JSON line: mapper, seconds (median frame), frame_seconds, first_frame_seconds (upload and shader
// compilation for the GPU mapper), width, height, threads, vtk_version, gl_renderer.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkFixedPointVolumeRayCastMapper.h>
#include <vtkFloatArray.h>
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkImageData.h>

#include <glm/matrix.hpp>
#include <vtkLight.h>
#include <vtkNew.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkVersion.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>

#include <volren/core/error.h>
#include <volren/core/image.h>
#include <volren/core/scene.h>
#include <volren/core/scene_file.h>

namespace {

using namespace volren;

vtkSmartPointer<vtkImageData> to_vtk_image(const Volume& volume) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    const glm::ivec3 dims = volume.dims();
    image->SetDimensions(dims.x, dims.y, dims.z);
    image->SetSpacing(volume.spacing().x, volume.spacing().y, volume.spacing().z);
    image->SetOrigin(volume.origin().x, volume.origin().y, volume.origin().z);
    int vtk_type = VTK_UNSIGNED_CHAR;
    switch (volume.type()) {
    case ScalarType::uint8: vtk_type = VTK_UNSIGNED_CHAR; break;
    case ScalarType::uint16: vtk_type = VTK_UNSIGNED_SHORT; break;
    case ScalarType::int16: vtk_type = VTK_SHORT; break;
    case ScalarType::float32: vtk_type = VTK_FLOAT; break;
    }
    image->AllocateScalars(vtk_type, 1);
    // Both store x fastest, then y, then z.
    std::copy(volume.bytes().begin(), volume.bytes().end(), static_cast<std::byte*>(image->GetScalarPointer()));
    return image;
}

vtkSmartPointer<vtkVolumeProperty> to_vtk_property(const Scene& scene) {
    if (scene.transfer_function_2d)
        throw Error("transfer_function: the VTK peer translates 1d transfer functions only");
    if (scene.classification != Classification::post)
        throw Error("classification: the VTK peer renders post-classified only (VTK's mappers classify samples)");
    if (scene.filter != Filter::nearest && scene.filter != Filter::trilinear)
        throw Error("filter: VTK's mappers interpolate nearest or trilinear only");
    vtkNew<vtkPiecewiseFunction> opacity;
    vtkNew<vtkColorTransferFunction> colour;
    const auto& points = scene.transfer_function.points;
    double previous = -1e300;
    for (const TransferFunctionPoint& point : points) {
        // VTK replaces a point at an existing value; volren's hard step (two points at one value) becomes two
        // points a hair apart, the later one winning from that value on, as in volren.
        double value = point.value;
        if (value <= previous) value = previous + 1e-6 * std::max(1.0, std::abs(previous));
        previous = value;
        opacity->AddPoint(value, point.alpha);
        colour->AddRGBPoint(value, point.rgb.r, point.rgb.g, point.rgb.b);
    }
    auto property = vtkSmartPointer<vtkVolumeProperty>::New();
    property->SetScalarOpacity(opacity);
    property->SetColor(colour);
    property->SetScalarOpacityUnitDistance(scene.transfer_function.opacity_unit_distance);
    if (scene.filter == Filter::nearest) property->SetInterpolationTypeToNearest();
    else property->SetInterpolationTypeToLinear();
    if (scene.shading) {
        property->ShadeOn();
        property->SetAmbient(scene.shading->ambient);
        property->SetDiffuse(scene.shading->diffuse);
        property->SetSpecular(scene.shading->specular);
        property->SetSpecularPower(scene.shading->shininess);
    } else {
        property->ShadeOff();
    }
    return property;
}

void set_camera(vtkRenderer& renderer, const Scene& scene) {
    // VTK 9.1's volume mappers ignore vtkImageData's direction matrix, so the image is handed over in the
    // volume's own frame (to_vtk_image) and the camera and light are turned into it, as volren's renderers do.
    // A turn is a rotation of the camera; a reflection (determinant -1) has no vtkCamera and is refused.
    const Volume& volume = *scene.volume;
    if (glm::determinant(volume.direction()) < 0.0)
        throw Error("peer_vtk: a volume whose direction mirrors the world (determinant -1) has no VTK camera");
    Camera camera = resolve_camera(scene);
    camera.position = volume.to_frame(camera.position);
    camera.look_at = volume.to_frame(camera.look_at);
    camera.up = volume.to_frame_direction(camera.up);
    vtkCamera* vtk_camera = renderer.GetActiveCamera();
    vtk_camera->SetPosition(camera.position.x, camera.position.y, camera.position.z);
    vtk_camera->SetFocalPoint(camera.look_at.x, camera.look_at.y, camera.look_at.z);
    vtk_camera->SetViewUp(camera.up.x, camera.up.y, camera.up.z);
    if (camera.projection == Projection::orthographic) {
        vtk_camera->ParallelProjectionOn();
        vtk_camera->SetParallelScale(camera.height / 2.0);
    } else {
        vtk_camera->ParallelProjectionOff();
        vtk_camera->SetViewAngle(camera.fov_y);
    }
    if (scene.shading && !scene.shading->headlight) {
        const glm::dvec3 centre = (scene.volume->bounds_min() + scene.volume->bounds_max()) * 0.5;
        const glm::dvec3 towards = centre + volume.to_frame_direction(scene.shading->light_direction);
        vtkNew<vtkLight> light;
        light->SetLightTypeToSceneLight();
        light->SetPositional(false);
        light->SetFocalPoint(centre.x, centre.y, centre.z);
        light->SetPosition(towards.x, towards.y, towards.z);
        renderer.AddLight(light);
    }
    renderer.ResetCameraClippingRange();
}

struct Arguments {
    std::string scene;
    std::string output;
    std::string mapper = "fixed";
    std::vector<std::string> overrides;
    int repeat = 5;
    int threads = 0;
};

int run(const Arguments& arguments) {
    const Scene scene = load_scene(arguments.scene, arguments.overrides);
    const int width = scene.image.width, height = scene.image.height;
    const vtkSmartPointer<vtkImageData> image = to_vtk_image(*scene.volume);
    const vtkSmartPointer<vtkVolumeProperty> property = to_vtk_property(scene);
    const glm::dvec3 spacing = scene.volume->spacing();
    const double sample_distance = scene.sampling.step * std::min({spacing.x, spacing.y, spacing.z});

    vtkSmartPointer<vtkVolumeMapper> mapper;
    std::string mapper_name;
    if (arguments.mapper == "fixed") {
        auto fixed = vtkSmartPointer<vtkFixedPointVolumeRayCastMapper>::New();
        fixed->SetAutoAdjustSampleDistances(0);
        fixed->SetLockSampleDistanceToInputSpacing(0);
        fixed->SetSampleDistance(sample_distance);
        fixed->SetInteractiveSampleDistance(sample_distance);
        fixed->SetImageSampleDistance(1.0);  // one ray per pixel, as volren
        if (arguments.threads > 0) fixed->SetNumberOfThreads(arguments.threads);
        mapper = fixed;
        mapper_name = "vtkFixedPointVolumeRayCastMapper";
    } else if (arguments.mapper == "gpu") {
        auto gpu = vtkSmartPointer<vtkGPUVolumeRayCastMapper>::New();
        gpu->SetAutoAdjustSampleDistances(0);
        gpu->SetLockSampleDistanceToInputSpacing(0);
        gpu->SetSampleDistance(sample_distance);
        gpu->SetUseJittering(scene.sampling.jitter ? 1 : 0);
        mapper = gpu;
        mapper_name = "vtkGPUVolumeRayCastMapper";
    } else {
        throw Error("--mapper: unknown mapper '" + arguments.mapper + "' (use fixed or gpu)");
    }
    mapper->SetInputData(image);

    vtkNew<vtkVolume> volume;
    volume->SetMapper(mapper);
    volume->SetProperty(property);
    vtkNew<vtkRenderer> renderer;
    renderer->AddVolume(volume);
    renderer->SetBackground(scene.image.background.r, scene.image.background.g, scene.image.background.b);
    vtkNew<vtkRenderWindow> window;
    window->SetOffScreenRendering(1);
    window->SetMultiSamples(0);
    window->AddRenderer(renderer);
    window->SetSize(width, height);
    set_camera(*renderer, scene);

    using Clock = std::chrono::steady_clock;
    auto frame = [&] {
        const auto start = Clock::now();
        renderer->GetActiveCamera()->Modified();
        window->Render();
        window->WaitForCompletion();
        return std::chrono::duration<double>(Clock::now() - start).count();
    };
    const double first_frame_seconds = frame();
    std::vector<double> frame_seconds;
    for (int n = 0; n < arguments.repeat; ++n)
        frame_seconds.push_back(frame());
    std::vector<double> sorted = frame_seconds;
    std::sort(sorted.begin(), sorted.end());

    vtkNew<vtkFloatArray> pixels;
    window->GetRGBAPixelData(0, 0, width - 1, height - 1, 0, pixels);
    if (pixels->GetNumberOfTuples() != static_cast<vtkIdType>(width) * height)
        throw Error("VTK returned " + std::to_string(pixels->GetNumberOfTuples()) + " pixels for a " +
                    std::to_string(width) + "x" + std::to_string(height) + " window");
    Image result(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            double tuple[4];
            pixels->GetTuple(static_cast<vtkIdType>(height - 1 - y) * width + x, tuple);  // GL rows run bottom-up
            result.at(x, y) = glm::vec4(tuple[0], tuple[1], tuple[2], tuple[3]);
        }
    if (!arguments.output.empty()) write_image(result, arguments.output);

    std::string gl_renderer;
    if (auto* gl_window = vtkOpenGLRenderWindow::SafeDownCast(window)) {
        const std::string capabilities = gl_window->ReportCapabilities();
        const auto at = capabilities.find("OpenGL renderer string:");
        if (at != std::string::npos) {
            const auto end = capabilities.find('\n', at);
            gl_renderer = capabilities.substr(at + 24, end - at - 24);
        }
    }
    const nlohmann::json line = {{"mapper", mapper_name},
                                 {"seconds", sorted[sorted.size() / 2]},
                                 {"frame_seconds", frame_seconds},
                                 {"first_frame_seconds", first_frame_seconds},
                                 {"width", width},
                                 {"height", height},
                                 {"sample_distance", sample_distance},
                                 {"threads", arguments.threads},
                                 {"vtk_version", vtkVersion::GetVTKVersion()},
                                 {"gl_renderer", gl_renderer}};
    std::cout << line.dump() << std::endl;
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app("volren_peer_vtk: render a volren scene with VTK's volume mappers (the benchmark's peer)");
    Arguments arguments;
    app.add_option("scene", arguments.scene, "Scene JSON file")->required();
    app.add_option("-o,--output", arguments.output, "Write the last frame here (.png or .exr)");
    app.add_option("--mapper", arguments.mapper,
                   "fixed (vtkFixedPointVolumeRayCastMapper) or gpu (vtkGPUVolumeRayCastMapper)");
    app.add_option("--set", arguments.overrides, "Override one scene value, key.path=value; repeatable")->take_all();
    app.add_option("--repeat", arguments.repeat, "Timed frames after one warm-up frame")->check(CLI::Range(1, 1000));
    app.add_option("--threads", arguments.threads, "vtkFixedPointVolumeRayCastMapper threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);
        std::cerr << "volren_peer_vtk: error: " << e.what() << " (see --help)\n";
        return e.get_exit_code();
    }
    try {
        return run(arguments);
    } catch (const std::exception& e) {
        std::cerr << "volren_peer_vtk: error: " << arguments.scene << ": " << e.what() << "\n";
        return 1;
    }
}
