// Compares a rendered image with its reference through OpenImageIO's ImageBufAlgo::compare and decides pass/fail
// from three stated limits: RMSE over all channels, the largest absolute difference, and the fraction of pixels
// allowed to differ by more than a per-pixel threshold. On failure it writes a diff image (|actual - reference|
// scaled by --diff-scale) so that the difference is visible.
//
//   volren_image_compare --reference R.png --actual A.png --diff D.png
//                        --max-rmse 0.004 --max-abs 0.1 --pixel-threshold 0.016 --max-fail-fraction 0.005

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "image_compare.h"

int main(int argc, char** argv) {
    CLI::App app("Compare a rendered image with its reference");
    std::string reference, actual, diff;
    volren::test::ImageLimits limits;
    double diff_scale = 8.0;
    app.add_option("--reference", reference, "Reference image")->required();
    app.add_option("--actual", actual, "Rendered image")->required();
    app.add_option("--diff", diff, "Where to write the diff image on failure")->required();
    app.add_option("--max-rmse", limits.max_rmse, "Largest RMSE over all pixels and channels")->required();
    app.add_option("--max-abs", limits.max_abs, "Largest absolute difference of any channel")->required();
    app.add_option("--pixel-threshold", limits.pixel_threshold, "A pixel fails when a channel differs by more");
    app.add_option("--max-fail-fraction", limits.max_fail_fraction, "Fraction of pixels allowed to fail");
    app.add_option("--diff-scale", diff_scale, "Multiplier for the diff image");
    CLI11_PARSE(app, argc, argv);

    OIIO::ImageBuf reference_image(reference), actual_image(actual);
    if (!reference_image.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
        std::fprintf(stderr, "cannot read reference %s: %s\n", reference.c_str(), reference_image.geterror().c_str());
        return 2;
    }
    if (!actual_image.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
        std::fprintf(stderr, "cannot read %s: %s\n", actual.c_str(), actual_image.geterror().c_str());
        return 2;
    }
    const auto& rs = reference_image.spec();
    const auto& as = actual_image.spec();
    if (rs.width != as.width || rs.height != as.height || rs.nchannels != as.nchannels) {
        std::fprintf(stderr, "size mismatch: reference %dx%dx%d, actual %dx%dx%d\n", rs.width, rs.height, rs.nchannels,
                     as.width, as.height, as.nchannels);
        return 1;
    }
    const volren::test::ImageComparison comparison =
        volren::test::compare_images(actual_image, reference_image, limits);
    const auto& result = comparison.results;
    const bool pass = comparison.pass;
    std::printf(
        "rmse %.6f (limit %.6f)  max_abs %.6f (limit %.6f) at (%d,%d)  pixels over %.4f: %.4f%% (limit %.4f%%)"
        "  -> %s\n",
        result.rms_error, limits.max_rmse, result.maxerror, limits.max_abs, result.maxx, result.maxy,
        limits.pixel_threshold, 100.0 * comparison.fail_fraction, 100.0 * limits.max_fail_fraction,
        pass ? "PASS" : "FAIL");
    if (!pass) {
        OIIO::ImageBuf difference = OIIO::ImageBufAlgo::absdiff(actual_image, reference_image);
        difference = OIIO::ImageBufAlgo::mul(difference, static_cast<float>(diff_scale));
        if (!difference.write(diff)) std::fprintf(stderr, "cannot write %s\n", diff.c_str());
        else std::printf("diff image (x%.0f): %s\n", diff_scale, diff.c_str());
    }
    return pass ? 0 : 1;
}
