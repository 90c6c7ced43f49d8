#include <fstream>

#include <catch2/catch.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/dataset/import.h"
#include "support/temp_dir.h"

using namespace anicoat;
namespace fs = std::filesystem;

namespace {

// Writes a two-slice capture (θd = 0 for every φh, θd > 0 only at φh = 90) as EXR files named
// by angle, each image filled with a value that encodes its angles.
void writeTwoSliceCapture(const fs::path& dir, bool withNames, std::ofstream* csv) {
    fs::create_directories(dir);
    const double ths[] = {0, 10, 20}, tds[] = {0, 30}, phs[] = {0, 90, 180, 270};
    for (double th : ths)
        for (double td : tds)
            for (double ph : phs) {
                if (td > 0 && ph != 90) continue;
                char name[64];
                std::snprintf(name, sizeof name,
                              withNames ? "th%02.0f_td%02.0f_ph%03.0f.exr" : "img_%02.0f_%02.0f_%03.0f.exr", th, td,
                              ph);
                writeExr(dir / name, Image(6, 4, 3, float(1.0 + th + td / 100.0 + ph / 1000.0)), PixelStorage::Float);
                if (csv) *csv << name << "," << th << "," << td << "," << ph << "\n";
            }
}

}  // namespace

TEST_CASE("import reads angles from file names and builds both slices", "[import]") {
    test::TempDir tmp("imp");
    writeTwoSliceCapture(tmp / "raw", true, nullptr);
    ImportOptions o;
    o.imagesDir = tmp / "raw";
    ImportSummary s;
    const Coating c = importCoating(o, &s);
    CHECK(s.images == 3 * 4 + 3 * 1);
    CHECK(c.grid.nTheta_h() == 3);
    CHECK(c.grid.nTheta_d() == 2);
    CHECK(c.grid.nPhi_h() == 4);
    REQUIRE(c.characteristic);
    CHECK(radToDeg(c.characteristic->phi_h) == Approx(90.0));
    CHECK(c.characteristic->images[c.grid.charIndex(2, 1)].at(0, 0, 0) == Approx(1.0 + 20 + 0.3 + 0.09));
    REQUIRE(c.anisotropic);
    CHECK(c.anisotropic->values[c.grid.anisoIndex(1, 2)] == Approx(1.0 + 10 + 0.18));  // gray: Y = value
    CHECK_FALSE(c.full);
    saveCoating(c, tmp / "coat");
    CHECK(validateDataset(tmp / "coat").empty());
}

TEST_CASE("import reads angles from a CSV", "[import]") {
    test::TempDir tmp("imp");
    fs::create_directories(tmp / "raw");
    std::ofstream csv(tmp / "raw/angles.csv");
    csv << "file,theta_h_deg,theta_d_deg,phi_h_deg\n";
    writeTwoSliceCapture(tmp / "raw", false, &csv);
    csv.close();
    ImportOptions o;
    o.imagesDir = tmp / "raw";
    o.anglesCsv = tmp / "raw/angles.csv";
    const Coating c = importCoating(o);
    CHECK(c.characteristic);
    CHECK(c.anisotropic);
}

TEST_CASE("import decodes sRGB PNG values to linear and applies the scale", "[import]") {
    test::TempDir tmp("imp");
    fs::create_directories(tmp / "raw");
    for (double th : {0.0, 5.0})
        for (double ph : {0.0, 180.0}) {
            char name[64];
            std::snprintf(name, sizeof name, "th%02.0f_td00_ph%03.0f.png", th, ph);
            writePng8(tmp / "raw" / name, Image(4, 4, 3, 0.5f));
        }
    ImportOptions o;
    o.imagesDir = tmp / "raw";
    o.scale = 2.0;
    const Coating c = importCoating(o);
    REQUIRE(c.anisotropic);
    // 128/255 decodes to about 0.2158 linear; times 2.
    CHECK(c.anisotropic->values[0] == Approx(2.0 * 0.21586).epsilon(1e-3));
}

TEST_CASE("import errors name the file and the problem", "[import][bad]") {
    test::TempDir tmp("imp");
    writeTwoSliceCapture(tmp / "raw", true, nullptr);
    ImportOptions o;
    o.imagesDir = tmp / "raw";
    SECTION("a name without angles") {
        writeExr(tmp / "raw/readme.exr", Image(6, 4, 3, 1.0f));
        CHECK_THROWS_WITH(importCoating(o), Catch::Contains("readme.exr") && Catch::Contains("no angles"));
    }
    SECTION("an image of another size") {
        writeExr(tmp / "raw/th10_td00_ph090.exr", Image(7, 4, 3, 1.0f));
        CHECK_THROWS_WITH(importCoating(o), Catch::Contains("th10_td00_ph090.exr") && Catch::Contains("7x4"));
    }
    SECTION("an image that belongs to no complete slice") {
        writeExr(tmp / "raw/th10_td30_ph180.exr", Image(6, 4, 3, 1.0f));
        CHECK_THROWS_WITH(importCoating(o),
                          Catch::Contains("th10_td30_ph180.exr") && Catch::Contains("no complete slice"));
    }
    SECTION("a negative value") {
        Image bad(6, 4, 3, 1.0f);
        bad.at(1, 1, 1) = -3.0f;
        writeExr(tmp / "raw/th10_td00_ph090.exr", bad, PixelStorage::Float);
        CHECK_THROWS_WITH(importCoating(o), Catch::Contains("th10_td00_ph090.exr") && Catch::Contains("negative"));
    }
    SECTION("a CSV naming a missing file") {
        std::ofstream(tmp / "angles.csv") << "file,theta_h_deg,theta_d_deg,phi_h_deg\nnothere.exr,0,0,0\n";
        o.anglesCsv = tmp / "angles.csv";
        CHECK_THROWS_WITH(importCoating(o), Catch::Contains("nothere.exr") && Catch::Contains("missing"));
    }
    SECTION("a CSV with a bad number") {
        std::ofstream(tmp / "angles.csv") << "file,theta_h_deg,theta_d_deg,phi_h_deg\nth00_td00_ph000.exr,zero,0,0\n";
        o.anglesCsv = tmp / "angles.csv";
        CHECK_THROWS_WITH(importCoating(o), Catch::Contains("line 2") && Catch::Contains("not a number"));
    }
}

TEST_CASE("import decides sRGB by content: a PNG named .exr is decoded, an EXR named .png is not",
          "[import][hostile]") {
    test::TempDir tmp("imp-sniff");
    fs::create_directories(tmp / "a");
    fs::create_directories(tmp / "b");
    for (double th : {0.0, 5.0})
        for (double ph : {0.0, 180.0}) {
            char name[64];
            std::snprintf(name, sizeof name, "th%02.0f_td00_ph%03.0f", th, ph);
            writePng8(tmp / "png.png", Image(4, 4, 3, 0.5f));
            fs::rename(tmp / "png.png", tmp / "a" / (std::string(name) + ".exr"));
            writeExr(tmp / "exr.exr", Image(4, 4, 3, 0.5f));
            fs::rename(tmp / "exr.exr", tmp / "b" / (std::string(name) + ".png"));
        }
    ImportOptions o;
    o.imagesDir = tmp / "a";
    const Coating a = importCoating(o);
    REQUIRE(a.anisotropic);
    CHECK(a.anisotropic->values[0] == Approx(0.21586).epsilon(1e-3));  // 128/255 sRGB-decoded
    o.imagesDir = tmp / "b";
    const Coating b = importCoating(o);
    REQUIRE(b.anisotropic);
    CHECK(b.anisotropic->values[0] == Approx(0.5).epsilon(1e-3));  // linear EXR values kept
    CHECK(sniffImageFormat(tmp / "a" / "th00_td00_ph000.exr") == ImageFormat::Png);
    CHECK(sniffImageFormat(tmp / "b" / "th00_td00_ph000.png") == ImageFormat::Exr);
}

TEST_CASE("import: crop bounds in 64 bits, CSV confined to the image folder, strict CSV numbers", "[import][hostile]") {
    test::TempDir tmp("imp-hostile");
    fs::create_directories(tmp / "raw");
    writeExr(tmp / "raw" / "th00_td00_ph000.exr", Image(8, 8, 3, 0.5f));
    ImportOptions o;
    o.imagesDir = tmp / "raw";
    o.crop = std::array<int, 4>{2147483000, 0, 1000, 4};
    CHECK_THROWS_WITH(importCoating(o), Catch::Contains("does not fit the 8x8 image"));
    o.crop.reset();
    writeExr(tmp / "outside.exr", Image(8, 8, 3, 0.5f));
    for (const std::string& name :
         {std::string("../outside.exr"), (tmp / "outside.exr").string(), std::string("./../raw/../../outside.exr")}) {
        std::ofstream(tmp / "a.csv") << "file,theta_h_deg,theta_d_deg,phi_h_deg\n" << name << ",0,0,0\n";
        o.anglesCsv = tmp / "a.csv";
        CHECK_THROWS_WITH(importCoating(o),
                          Catch::Contains("a.csv line 2") && Catch::Contains("outside the image folder"));
    }
    fs::create_symlink(tmp / "outside.exr", tmp / "raw" / "link.exr");
    std::ofstream(tmp / "a.csv") << "file,theta_h_deg,theta_d_deg,phi_h_deg\nlink.exr,0,0,0\n";
    CHECK_THROWS_WITH(importCoating(o), Catch::Contains("outside the image folder"));
    std::ofstream(tmp / "a.csv") << "file,theta_h_deg,theta_d_deg,phi_h_deg\r\nth00_td00_ph000.exr,0.5abc,0,0\r\n";
    CHECK_THROWS_WITH(importCoating(o), Catch::Contains("theta_h_deg") && Catch::Contains("'0.5abc' is not a number"));
    // Trailing '\r' and spaces are fine.
    std::ofstream(tmp / "a.csv") << "file,theta_h_deg,theta_d_deg,phi_h_deg\r\nth00_td00_ph000.exr,0 ,0,0\r\n";
    CHECK_NOTHROW(importCoating(o));
}
