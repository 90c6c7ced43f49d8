// libFuzzer entry point for the protocol parser (built only with clang).
#include "fuzz_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    anicoat::test::fuzzProtocolOnce(data, size);
    return 0;
}
