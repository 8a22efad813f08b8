#pragma once
// A linear-light RGBA image, and reading/writing it through OpenImageIO.

#include <filesystem>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace volren {

/// Row-major, row 0 at the top. RGB holds the composited colour (background included), A the ray's opacity.
class Image {
public:
    Image() = default;
    Image(int width, int height, glm::vec4 fill = glm::vec4(0.0f));

    int width() const { return width_; }
    int height() const { return height_; }
    glm::vec4& at(int x, int y) { return pixels_[static_cast<std::size_t>(y) * width_ + x]; }
    const glm::vec4& at(int x, int y) const { return pixels_[static_cast<std::size_t>(y) * width_ + x]; }
    std::vector<glm::vec4>& pixels() { return pixels_; }
    const std::vector<glm::vec4>& pixels() const { return pixels_; }

private:
    int width_ = 0;
    int height_ = 0;
    std::vector<glm::vec4> pixels_;
};

/// Root-mean-square difference over the RGB channels of two images of the same size (alpha not counted): the
/// metric of the image tests and of sampling.max_error. 0 for empty images.
double rgb_rmse(const Image& a, const Image& b);

/// Writes by extension: .exr keeps linear float RGBA; .png stores 8-bit RGB, linear values (no gamma),
/// rounded and clamped to [0,1]. Throws volren::Error naming the path on failure or an unknown extension.
void write_image(const Image& image, const std::filesystem::path& path);

/// Reads any image OpenImageIO knows into float RGBA (missing channels: alpha 1). Throws volren::Error.
Image read_image(const std::filesystem::path& path);

}  // namespace volren
