// libFuzzer target: the NRRD reader (.nrrd attached, .nhdr detached) (see fuzz_driver.h).

#include <cstddef>
#include <cstdint>

#include "fuzz_driver.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    volren_fuzz::run(volren_fuzz::Target::nrrd, {data, size});
    return 0;
}
