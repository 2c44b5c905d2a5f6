// libFuzzer target: the .npy density volume reader (scene/npy.h: parseNpyVolume). Any input must
// give a volume or an error, never a crash, a sanitizer report, a hang or runaway memory.
#include <cstddef>
#include <cstdint>

#include "scene/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    auto volume = stepmap::parseNpyVolume(data, size, "fuzz.npy");
    (void)volume;
    return 0;
}
