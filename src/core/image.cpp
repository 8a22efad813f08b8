#include <volren/core/image.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>

#include <volren/core/error.h>

namespace volren {

Image::Image(int width, int height, glm::vec4 fill) : width_(width), height_(height) {
    if (width <= 0 || height <= 0) throw Error("image size must be positive");
    pixels_.assign(static_cast<std::size_t>(width) * height, fill);
}

double rgb_rmse(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height())
        throw Error("rgb_rmse: the images differ in size (" + std::to_string(a.width()) + "x" +
                    std::to_string(a.height()) + " and " + std::to_string(b.width()) + "x" +
                    std::to_string(b.height()) + ")");
    if (a.pixels().empty()) return 0.0;
    double sum = 0.0;
    for (std::size_t n = 0; n < a.pixels().size(); ++n)
        for (int c = 0; c < 3; ++c) {
            const double difference = a.pixels()[n][c] - b.pixels()[n][c];
            sum += difference * difference;
        }
    return std::sqrt(sum / (3.0 * double(a.pixels().size())));
}

void write_image(const Image& image, const std::filesystem::path& path) {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
    if (extension != ".png" && extension != ".exr")
        throw Error(path.string() + ": unsupported image format (use .png or .exr)");
    auto output = OIIO::ImageOutput::create(path.string());
    if (!output) throw Error(path.string() + ": cannot create image writer: " + OIIO::geterror());
    bool ok = false;
    if (extension == ".exr") {
        OIIO::ImageSpec spec(image.width(), image.height(), 4, OIIO::TypeDesc::FLOAT);
        spec.attribute("oiio:ColorSpace", "Linear");
        ok = output->open(path.string(), spec) && output->write_image(OIIO::TypeDesc::FLOAT, image.pixels().data());
    } else {
        // 8-bit RGB, linear values: the renderer's colours are defined linear, no gamma is applied.
        std::vector<unsigned char> bytes(static_cast<std::size_t>(image.width()) * image.height() * 3);
        for (std::size_t n = 0; n < image.pixels().size(); ++n)
            for (int c = 0; c < 3; ++c) {
                const float v = image.pixels()[n][c];
                const float clamped = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
                bytes[n * 3 + c] = static_cast<unsigned char>(std::lround(clamped * 255.0f));
            }
        OIIO::ImageSpec spec(image.width(), image.height(), 3, OIIO::TypeDesc::UINT8);
        ok = output->open(path.string(), spec) && output->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    }
    if (!ok) throw Error(path.string() + ": cannot write image: " + output->geterror());
    if (!output->close()) throw Error(path.string() + ": cannot write image: " + output->geterror());
}

Image read_image(const std::filesystem::path& path) {
    auto input = OIIO::ImageInput::open(path.string());
    if (!input) throw Error(path.string() + ": cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = input->spec();
    std::vector<float> values(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
    if (!input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, values.data()))
        throw Error(path.string() + ": cannot read image: " + input->geterror());
    Image image(spec.width, spec.height, glm::vec4(0, 0, 0, 1));
    for (std::size_t n = 0; n < image.pixels().size(); ++n) {
        glm::vec4& pixel = image.pixels()[n];
        for (int c = 0; c < std::min(spec.nchannels, 4); ++c)
            pixel[c] = values[n * spec.nchannels + c];
        if (spec.nchannels == 1) pixel = glm::vec4(glm::vec3(pixel.r), 1.0f);
    }
    return image;
}

}  // namespace volren
