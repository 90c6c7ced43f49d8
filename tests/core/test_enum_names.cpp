// The enum <-> name helper: both lookups, the listing, the error message and the uniqueness check;
// and the tables of anicoat's enums that go through it.
#include <catch2/catch.hpp>

#include <string>

#include <nlohmann/json.hpp>

#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/framework/reconstruct.h"
#include "anicoat/core/synth/synth.h"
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

TEST_CASE("the rules' and searches' names round-trip and a bad one is named with the accepted ones", "[util][enum]") {
    for (CompositionRule r : {CompositionRule::Paper, CompositionRule::Internal})
        CHECK(parseCompositionRule(compositionName(r)) == r);
    for (AzimuthRule r : {AzimuthRule::LogMean, AzimuthRule::LogMedian})
        CHECK(parseAzimuthRule(azimuthRuleName(r)) == r);
    for (ShiftSearch r : {ShiftSearch::Nearest, ShiftSearch::BelowOnly}) CHECK(parseShiftSearch(searchName(r)) == r);
    CHECK(std::string(compositionName(CompositionRule::Internal)) == "internal");
    CHECK(std::string(azimuthRuleName(AzimuthRule::LogMean)) == "log-mean");
    CHECK(std::string(searchName(ShiftSearch::BelowOnly)) == "below");
    CHECK_THROWS_WITH(parseCompositionRule("ratio"), "composition 'ratio' is not one of paper, internal");
    CHECK_THROWS_WITH(parseAzimuthRule("median"), "azimuth rule 'median' is not one of log-mean, log-median");
    CHECK_THROWS_WITH(parseShiftSearch("up"), "shift search 'up' is not one of nearest, below");

    // The alignment symmetry of the synthetic coatings' parameters, both ways.
    SynthParams p = synthPreset("aligned-gold");
    for (AlignmentSymmetry s : {AlignmentSymmetry::OneSided, AlignmentSymmetry::TwoSided}) {
        p.symmetry = s;
        CHECK(SynthParams::fromJson(p.toJson()).symmetry == s);
    }
    nlohmann::json j = p.toJson();
    CHECK(j["symmetry"] == "two-sided");
    j["symmetry"] = "sideways";
    CHECK_THROWS_WITH(SynthParams::fromJson(j),
                      "synth parameter 'symmetry' = 'sideways' is not one of one-sided, two-sided");
    j["symmetry"] = 2;
    CHECK_THROWS_WITH(SynthParams::fromJson(j), Catch::Contains("must be a string, one of one-sided, two-sided"));
}
