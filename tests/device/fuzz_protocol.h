// The protocol fuzz body: one input through every parser of the line protocol. Shared by the
// bounded mutation loop in the test suite and the libFuzzer target (clang builds).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "anicoat/device/protocol.h"

namespace anicoat::test {

// Returns a value derived from the parse so that nothing is optimised away. Must never throw or
// crash, whatever the bytes.
inline std::size_t fuzzProtocolOnce(const std::uint8_t* data, std::size_t size) {
    using namespace anicoat::device;
    std::size_t acc = 0;
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    LineAssembler lines;
    lines.feed(bytes.data(), bytes.size());
    while (auto l = lines.next()) {
        const ParseResult r = parseLine(*l);
        acc += static_cast<std::size_t>(r.status);
        if (r.status == ParseStatus::Ok) {
            acc += r.message.args.size();
            for (const auto& a : r.message.args) {
                std::vector<std::uint8_t> out;
                acc += base64Decode(a, out) ? out.size() : 1;
                double d;
                std::uint64_t u;
                acc += parseDouble(a, d) + parseUnsigned(a, u);
            }
            // A parsed message re-encodes to a line that parses to the same message.
            const std::string again = encodeLine(r.message);
            const ParseResult r2 = parseLine(std::string_view(again).substr(0, again.size() - 1));
            if (r2.status != ParseStatus::Ok || !(r2.message == r.message)) __builtin_trap();
        }
    }
    acc += static_cast<std::size_t>(parseLine(bytes).status);
    return acc;
}

}  // namespace anicoat::test
