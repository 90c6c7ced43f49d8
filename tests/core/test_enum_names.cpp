// The enum <-> name helper: both lookups, the listing, the error message and the uniqueness check.
#include <catch2/catch.hpp>

#include "anicoat/core/util/enum_names.h"

using namespace anicoat;

namespace {
enum class Fruit { Apple, Pear, Quince };
constexpr auto kFruits =
    enumNames<Fruit>("fruit", {{Fruit::Apple, "apple"}, {Fruit::Pear, "pear"}, {Fruit::Quince, "quince"}});
static_assert(kFruits.size() == 3);
static_assert(kFruits.unique());
static_assert(kFruits.name(Fruit::Pear) == "pear");
static_assert(*kFruits.find("quince") == Fruit::Quince);
static_assert(!kFruits.find("plum"));
constexpr auto kDuplicateName = enumNames<Fruit>("fruit", {{Fruit::Apple, "apple"}, {Fruit::Pear, "apple"}});
static_assert(!kDuplicateName.unique());
constexpr auto kDuplicateValue = enumNames<Fruit>("fruit", {{Fruit::Apple, "apple"}, {Fruit::Apple, "pear"}});
static_assert(!kDuplicateValue.unique());
}  // namespace

TEST_CASE("enum names: round trip, listing and a message naming the bad word", "[util][enum]") {
    for (const EnumName<Fruit>& e : kFruits) {
        CHECK(kFruits.parse(e.name) == e.value);
        CHECK(kFruits.name(e.value) == e.name);
    }
    CHECK(kFruits.list() == "apple, pear, quince");
    CHECK(kFruits.list("|") == "apple|pear|quince");
    CHECK_THROWS_WITH(kFruits.parse("Apple"), "fruit 'Apple' is not one of apple, pear, quince");
    CHECK_THROWS_AS(kFruits.parse(""), ValueError);
    // A value outside the table is a bug, not a user error.
    CHECK_THROWS_AS(kFruits.name(static_cast<Fruit>(7)), InvariantError);
}
