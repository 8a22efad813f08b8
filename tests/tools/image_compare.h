#pragma once
// The image tests' pass/fail rule, shared by the comparison tool (image_compare.cpp) and its own test: RMSE over all
// channels, the largest absolute difference, and the fraction of pixels with a channel off by more than a threshold.

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

namespace volren::test {

struct ImageLimits {
    double max_rmse = 0.0;
    double max_abs = 0.0;
    double pixel_threshold = 0.0;    ///< a pixel fails when a channel differs by more
    double max_fail_fraction = 0.0;  ///< of the pixels
};

struct ImageComparison {
    OIIO::ImageBufAlgo::CompareResults results;
    double fail_fraction = 0.0;
    bool pass = false;
};

/// Images of the same size and channel count, read as float.
inline ImageComparison compare_images(const OIIO::ImageBuf& actual, const OIIO::ImageBuf& reference,
                                      const ImageLimits& limits) {
    ImageComparison comparison;
    comparison.results =
        OIIO::ImageBufAlgo::compare(actual, reference, float(limits.pixel_threshold), float(limits.pixel_threshold));
    const double pixels = double(reference.spec().width) * double(reference.spec().height);
    comparison.fail_fraction = double(comparison.results.nfail) / pixels;
    comparison.pass = comparison.results.rms_error <= limits.max_rmse &&
                      comparison.results.maxerror <= limits.max_abs &&
                      comparison.fail_fraction <= limits.max_fail_fraction;
    return comparison;
}

}  // namespace volren::test
