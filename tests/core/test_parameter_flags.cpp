// Library messages name parameters; executables map them to their flags.
#include <catch2/catch.hpp>

#include "anicoat/core/util/parameter_flags.h"

using namespace anicoat;

TEST_CASE("parameter names map to flags, everything else stays", "[util][flags]") {
    CHECK(renameParameters("capture: no serial port (parameter 'port')", {{"outDir", "--out"}, {"port", "--port"}}) ==
          "capture: no serial port (--port)");
    // Every occurrence, several parameters, and names that only share a prefix stay apart.
    CHECK(renameParameters("parameter 'crop' and parameter 'cropped' and parameter 'crop'", {{"crop", "--crop"}}) ==
          "--crop and parameter 'cropped' and --crop");
    CHECK(renameParameters("parameter 'a' b parameter 'b'", {{"a", "--a"}, {"b", "--bee"}}) == "--a b --bee");
    // A flag that contains its own parameter's pattern is not replaced again.
    CHECK(renameParameters("x parameter 'p' y", {{"p", "parameter 'p'!"}}) == "x parameter 'p'! y");
    CHECK(renameParameters("no parameters here", {{"port", "--port"}}) == "no parameters here");
}
