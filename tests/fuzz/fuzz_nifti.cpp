// libFuzzer target: the NIfTI-1 reader (.nii, and .nii.gz for a gzip stream) (see fuzz_driver.h).

#include <cstddef>
#include <cstdint>

#include "fuzz_driver.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    volren_fuzz::run(volren_fuzz::Target::nifti, {data, size});
    return 0;
}
