// libFuzzer target: a DICOM series of one to three files cut from the input (GDCM behind the reader) (see
// fuzz_driver.h).

#include <cstddef>
#include <cstdint>

#include "fuzz_driver.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    volren_fuzz::run(volren_fuzz::Target::dicom, {data, size});
    return 0;
}
