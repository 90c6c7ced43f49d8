#include "anicoat/core/util/parameter_flags.h"

namespace anicoat {

std::string renameParameters(std::string message, std::initializer_list<ParameterFlag> flags) {
    for (const ParameterFlag& f : flags) {
        const std::string quoted = "parameter '" + std::string(f.parameter) + "'";
        for (std::size_t at = message.find(quoted); at != std::string::npos;
             at = message.find(quoted, at + f.flag.size()))
            message.replace(at, quoted.size(), f.flag);
    }
    return message;
}

}  // namespace anicoat
