// libFuzzer target: arbitrary bytes as an NFF scene (the Standard Procedural Databases' format).
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/scene/nff_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string input(reinterpret_cast<const char*>(data), size);
    auto scene = rayfarm::scene::ParseNffText(input, "scene.nff");
    (void)scene.ok();  // either outcome is fine; only crashes, hangs and UB are findings
    return 0;
}
