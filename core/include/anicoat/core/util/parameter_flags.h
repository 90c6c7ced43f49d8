// Libraries name an option in their messages as `parameter 'NAME'`, NAME being the field of its
// options struct (CaptureOptions::outDir -> parameter 'outDir'); they know nothing of command
// lines. An executable reports such a message under its own flags:
//   renameParameters(e.what(), {{"outDir", "--out"}, {"port", "--port"}})
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

namespace anicoat {

struct ParameterFlag {
    std::string_view parameter;  // "outDir"
    std::string_view flag;       // "--out"
};

// `message` with every "parameter 'P'" of the table replaced by its flag; the rest unchanged.
std::string renameParameters(std::string message, std::initializer_list<ParameterFlag> flags);

}  // namespace anicoat
