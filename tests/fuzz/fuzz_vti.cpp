// libFuzzer target: the VTK XML image data reader (our pre-read check, then vtkXMLImageDataReader) (see fuzz_driver.h).

#include <cstddef>
#include <cstdint>

#include "fuzz_driver.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    volren_fuzz::run(volren_fuzz::Target::vti, {data, size});
    return 0;
}
