#include "support/fixtures.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/accelerators.h>
#include <cryptomatte/manifest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <optional>
#include <random>

namespace cm = cryptomatte;
namespace fs = std::filesystem;
using cryptomatte::test::TempDir;

namespace {

const fs::path kConformance = cryptomatte::test::kSamples;
const fs::path kData = fs::path(CRYPTOMATTE_TEST_DATA_DIR) / "manifests";
const std::string kFile = "shot.exr";
const std::string kType = "CryptoObject";


cm::Manifest parse(std::string_view json, cm::Warnings* warnings = nullptr) {
    return cm::Manifest::parse(json, kFile, kType, warnings);
}

std::vector<std::string> messages(const cm::Warnings& warnings) {
    std::vector<std::string> out;
    for (const cm::Warning& w : warnings) out.push_back(w.message);
    return out;
}

// The reason of the Error that parsing throws, or a note that it did not throw.
std::string parse_error(std::string_view json) {
    try {
        parse(json);
    } catch (const cm::Error& e) {
        EXPECT_EQ(e.file(), kFile);
        EXPECT_EQ(e.type(), kType);
        return e.reason();
    }
    return "(no error)";
}

std::vector<std::string> names(const cm::Manifest& m) {
    std::vector<std::string> out;
    for (const cm::ManifestEntry& e : m.entries()) out.push_back(e.name);
    return out;
}


std::string refusal(const fs::path& exr, std::string_view manif_file) {
    try {
        cm::resolve_sidecar_path(exr, manif_file, kType);
    } catch (const cm::Error& e) {
        EXPECT_EQ(e.file(), exr.string());
        EXPECT_EQ(e.type(), kType);
        return e.reason();
    }
    return "(accepted)";
}

}  // namespace

// ---- conformance samples ------------------------------------------------------------------

TEST(ManifestConformance, BunnySidecarHasOneRealCollision) {
    cm::Warnings warnings;
    const cm::Manifest m = cm::load_sidecar_manifest(
        kConformance / "bunny_CryptoObject_manifest.json", kType, &warnings);
    EXPECT_TRUE(warnings.empty());
    EXPECT_EQ(m.size(), 32166u);
    const std::vector<cm::Collision> collisions = m.collisions();
    ASSERT_EQ(collisions.size(), 1u);
    EXPECT_EQ(cm::id_to_hex(collisions[0].id), "4fda530c");
    EXPECT_EQ(collisions[0].names,
              (std::vector<std::string>{"flowerA.flowerA_stem.:2841", "plant.smallLeaf2.:133"}));
    EXPECT_EQ(m.find("flowerA.flowerA_stem.:2841"), 0x4fda530cu);
    EXPECT_EQ(m.find("plant.smallLeaf2.:133"), 0x4fda530cu);
    EXPECT_EQ(m.find("bunny"), 0x13851a76u);
    EXPECT_EQ(m.names_for(0x4fda530c).size(), 2u);
}

TEST(ManifestConformance, DebugImageSidecarThroughTheExrFolder) {
    const fs::path exr = kConformance / "sidecar_manifest.exr";
    const fs::path sidecar =
        cm::resolve_sidecar_path(exr, "sidecar_manifest.crypto_asset.json", "crypto_asset");
    const cm::Manifest m = cm::load_sidecar_manifest(sidecar, "crypto_asset");
    EXPECT_EQ(m.size(), 8u);
    EXPECT_EQ(m.find("default"), 0x42c9679fu);
    EXPECT_EQ(m.find("default"), cm::id_from_name("default"));
    EXPECT_EQ(names(m).front(), "default");
    EXPECT_EQ(names(m).back(), "rightAsset");
}

// ---- parsing --------------------------------------------------------------------------------

TEST(ManifestParse, KeepsFileOrderAndIndexesBothWays) {
    const cm::Manifest m = parse(R"({"zeta":"40000003","alpha":"40000001","mid":"4000000A"})");
    EXPECT_EQ(names(m), (std::vector<std::string>{"zeta", "alpha", "mid"}));
    EXPECT_EQ(m.find("mid"), 0x4000000au);  // upper case hex is fine
    EXPECT_EQ(m.find("nope"), std::nullopt);
    EXPECT_TRUE(m.contains(0x40000001));
    EXPECT_FALSE(m.contains(0x40000004));
    EXPECT_EQ(m.names_for(0x40000003), (std::vector<std::string_view>{"zeta"}));
}

TEST(ManifestParse, EmptyObjectIsAnEmptyManifest) {
    cm::Warnings warnings;
    EXPECT_TRUE(parse(" {} ", &warnings).empty());
    EXPECT_TRUE(warnings.empty());
}

TEST(ManifestParse, RawHashManifestGetsTheExponentFix) {
    // Blender and Cycles write the raw hash; the pixels hold the fixed bits.
    ASSERT_EQ(cm::murmur3_32("obj45"), 0x00734d5cu);
    ASSERT_EQ(cm::murmur3_32("obj520"), 0x7fbb01edu);
    cm::Warnings warnings;
    const cm::Manifest m = cm::load_sidecar_manifest(kData / "raw_hash.json", kType, &warnings);
    EXPECT_TRUE(warnings.empty());
    EXPECT_EQ(m.find("obj45"), 0x00f34d5cu);
    EXPECT_EQ(m.find("obj520"), 0x7f3b01edu);
    for (const cm::ManifestEntry& e : m.entries()) EXPECT_EQ(e.id, cm::id_from_name(e.name));
    // A correct manifest is left alone.
    EXPECT_EQ(parse(R"({"obj45":"00f34d5c"})").find("obj45"), 0x00f34d5cu);
    EXPECT_EQ(m.to_json(), R"({"obj45":"00f34d5c","obj520":"7f3b01ed","torus":"f19c73fd"})");
}

TEST(ManifestParse, NamesKeepEscapesAndUnicode) {
    const cm::Manifest m =
        parse(R"({"a\"b":"00000001","back\\slash":"00000002","\u0440\u0430\u0432":"00000003",)"
              R"("равнина":"00000004","":"00000005"})");
    EXPECT_EQ(names(m), (std::vector<std::string>{"a\"b", "back\\slash", "рав", "равнина", ""}));
}

TEST(ManifestParse, WrongValuesAreSkippedWithAWarning) {
    cm::Warnings warnings;
    const cm::Manifest m = cm::Manifest::parse(
        R"({"a":1,"b":"12","good":"00000001","c":null,"d":"0000000g","e":{"x":"00000002"},)"
        R"("f":[1,"00000003"],"g":true,"h":1.5e3,"i":"000000001","also good":"00000004"})",
        kFile, kType, &warnings);
    EXPECT_EQ(names(m), (std::vector<std::string>{"good", "also good"}));
    EXPECT_EQ(messages(warnings),
              (std::vector<std::string>{
                  R"(manifest entry "a": value 1 is not 8 hex digits; skipped)",
                  R"(manifest entry "b": value "12" is not 8 hex digits; skipped)",
                  R"(manifest entry "c": value null is not 8 hex digits; skipped)",
                  R"(manifest entry "d": value "0000000g" is not 8 hex digits; skipped)",
                  R"(manifest entry "e": value {...} is not 8 hex digits; skipped)",
                  R"(manifest entry "f": value [...] is not 8 hex digits; skipped)",
                  R"(manifest entry "g": value true is not 8 hex digits; skipped)",
                  R"(manifest entry "h": value 1.5e3 is not 8 hex digits; skipped)",
                  R"(manifest entry "i": value "000000001" is not 8 hex digits; skipped)",
              }));
    ASSERT_FALSE(warnings.empty());
    EXPECT_EQ(warnings[0].file, kFile);
    EXPECT_EQ(warnings[0].type, kType);
    EXPECT_EQ(warnings[0].text(),
              "shot.exr: CryptoObject: manifest entry \"a\": value 1 is not 8 hex digits; skipped");
}

TEST(ManifestParse, OnlyWrongValuesGiveAnEmptyManifestWithWarnings) {
    cm::Warnings warnings;
    EXPECT_TRUE(parse(R"({"a":1})", &warnings).empty());
    EXPECT_EQ(messages(warnings),
              (std::vector<std::string>{
                  R"(manifest entry "a": value 1 is not 8 hex digits; skipped)"}));
}

TEST(ManifestParse, LongValuesAreShortenedInWarnings) {
    cm::Warnings warnings;
    parse("{\"n\":\"" + std::string(1000, 'x') + "\"}", &warnings);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0].message, "manifest entry \"n\": value \"" + std::string(80, 'x') +
                                       "\"... is not 8 hex digits; skipped");
}

TEST(ManifestParse, DuplicateNamesKeepTheLastValueAndWarn) {
    cm::Warnings warnings;
    const cm::Manifest m = parse(
        R"({"a":"40000001","b":"40000002","a":"40000003","c":"40000004","a":"40000005"})",
        &warnings);
    EXPECT_EQ(names(m), (std::vector<std::string>{"a", "b", "c"}));
    EXPECT_EQ(m.find("a"), 0x40000005u);
    EXPECT_EQ(m.find("c"), 0x40000004u);
    EXPECT_FALSE(m.contains(0x40000001));
    EXPECT_FALSE(m.contains(0x40000003));
    EXPECT_EQ(m.names_for(0x40000004), std::vector<std::string_view>{"c"});
    EXPECT_EQ(messages(warnings),
              (std::vector<std::string>{
                  R"(manifest entry "a" appears more than once; its later value 40000003 )"
                  "replaces 40000001",
                  R"(manifest entry "a" appears more than once; its later value 40000005 )"
                  "replaces 40000003"}));
}

// ---- repaired breakages ---------------------------------------------------------------------

const std::string kTrailingCommaWarning =
    "manifest has a trailing comma before its closing \"}\", as Arnold writes when it stops at "
    "its 100,000-name cap, so names may be missing; removed the comma";
const std::string kLoneBraceWarning =
    "manifest is a lone \"}\", as Cycles writes for an empty manifest; read as an empty manifest";

TEST(ManifestRepair, ArnoldTrailingComma) {
    cm::Warnings warnings;
    const cm::Manifest m =
        cm::load_sidecar_manifest(kData / "arnold_trailing_comma.json", kType, &warnings);
    EXPECT_EQ(names(m), (std::vector<std::string>{"zeta", "alpha", "mid"}));
    EXPECT_EQ(messages(warnings), std::vector<std::string>{kTrailingCommaWarning});
    EXPECT_EQ(warnings[0].file, (kData / "arnold_trailing_comma.json").string());

    warnings.clear();
    EXPECT_EQ(parse(R"({"a":"40000001",})", &warnings).find("a"), 0x40000001u);
    EXPECT_EQ(messages(warnings), std::vector<std::string>{kTrailingCommaWarning});
}

TEST(ManifestRepair, CyclesLoneBrace) {
    for (const char* text : {"}", " \n}\r\n"}) {
        cm::Warnings warnings;
        EXPECT_TRUE(parse(text, &warnings).empty());
        EXPECT_EQ(messages(warnings), std::vector<std::string>{kLoneBraceWarning});
    }
    cm::Warnings warnings;
    EXPECT_TRUE(cm::load_sidecar_manifest(kData / "cycles_empty.json", kType, &warnings).empty());
    EXPECT_EQ(messages(warnings), std::vector<std::string>{kLoneBraceWarning});
}

TEST(ManifestRepair, UnescapedQuotesInNames) {
    cm::Warnings warnings;
    const cm::Manifest m =
        cm::load_sidecar_manifest(kData / "unescaped_quotes.json", kType, &warnings);
    EXPECT_EQ(names(m), (std::vector<std::string>{"say \"hi\"", "plain", "the \"end\""}));
    EXPECT_EQ(m.find("say \"hi\""), 0x0a1b2c3du);
    EXPECT_EQ(m.find("the \"end\""), 0x4000000au);
    EXPECT_EQ(messages(warnings),
              (std::vector<std::string>{"manifest has unescaped double quotes in 2 names "
                                        R"((first: "say \"hi\""); escaped them)"}));

    warnings.clear();
    EXPECT_EQ(names(parse(R"({"say "hi"":"0a1b2c3d"})", &warnings)),
              std::vector<std::string>{"say \"hi\""});
    EXPECT_EQ(messages(warnings),
              (std::vector<std::string>{"manifest has unescaped double quotes in 1 name "
                                        R"((first: "say \"hi\""); escaped them)"}));
}

TEST(ManifestRepair, QuotesAndTrailingCommaTogether) {
    cm::Warnings warnings;
    const cm::Manifest m = parse("{\"a \"b\"\":\"40000001\",\n}", &warnings);
    EXPECT_EQ(names(m), std::vector<std::string>{"a \"b\""});
    EXPECT_EQ(messages(warnings),
              (std::vector<std::string>{kTrailingCommaWarning,
                                        "manifest has unescaped double quotes in 1 name "
                                        R"((first: "a \"b\""); escaped them)"}));
}

TEST(ManifestRepair, FailedRepairReportsTheOriginalError) {
    const std::string original =
        "manifest is not valid JSON at byte 7 (line 1, column 8): syntax error while parsing "
        "object separator - invalid literal; last read: '\"say \"h'; expected ':'";
    EXPECT_EQ(parse_error(R"({"say "hi"" "0a1b2c3d"})"), original);
    // Repairable quotes next to a second, unrepairable problem.
    EXPECT_EQ(parse_error(R"({"say "hi"":"0a1b2c3d","b":1 2})"), original);
    // The position is in the text as given, before the trailing comma was taken out.
    EXPECT_EQ(parse_error("{\"b\":tru,\n}"),
              "manifest is not valid JSON at byte 8 (line 1, column 9): syntax error while "
              "parsing value - invalid literal; last read: '\"b\":tru,'");
}

// ---- errors ---------------------------------------------------------------------------------

TEST(ManifestErrors, EmptyInput) {
    EXPECT_EQ(parse_error(""), "manifest is empty");
    EXPECT_EQ(parse_error(" \n\t\r\n"), "manifest is empty");
}

TEST(ManifestErrors, NotAnObject) {
    EXPECT_EQ(parse_error("[1,2]"),
              "manifest must be a JSON object of names to 8 hex digits, not an array");
    EXPECT_EQ(parse_error(R"("x")"),
              "manifest must be a JSON object of names to 8 hex digits, not a string");
    EXPECT_EQ(parse_error("42"),
              "manifest must be a JSON object of names to 8 hex digits, not a number");
    EXPECT_EQ(parse_error("null"),
              "manifest must be a JSON object of names to 8 hex digits, not null");
}

TEST(ManifestErrors, InvalidJsonNamesThePosition) {
    EXPECT_EQ(parse_error(R"({"a":"0000000)"),
              "manifest is not valid JSON at byte 13 (line 1, column 14): syntax error while "
              "parsing value - invalid string: missing closing quote; last read: '\"0000000'");
    EXPECT_EQ(parse_error(R"({"a" "b"})"),
              "manifest is not valid JSON at byte 7 (line 1, column 8): syntax error while "
              "parsing object separator - unexpected string literal; expected ':'");
    EXPECT_EQ(parse_error("{\n  \"a\": \"00000001\"\n  \"b\": \"00000002\"\n}"),
              "manifest is not valid JSON at byte 24 (line 3, column 5): syntax error while "
              "parsing object - unexpected string literal; expected '}'");
    EXPECT_EQ(parse_error(R"({"a":"00000001"} x)"),
              "manifest is not valid JSON at byte 17 (line 1, column 18): syntax error while "
              "parsing value - invalid literal; last read: '\"00000001\"} x'; expected end of "
              "input");
    EXPECT_EQ(parse_error("{"),
              "manifest is not valid JSON at byte 1 (line 1, column 2): syntax error while "
              "parsing object key - unexpected end of input; expected string literal");
    EXPECT_EQ(parse_error("{\"\xff\":\"00000001\"}"),
              "manifest is not valid JSON at byte 2 (line 1, column 3): syntax error while "
              "parsing object key - invalid string: ill-formed UTF-8 byte; last read: '\"\xff'; "
              "expected string literal");
}

TEST(ManifestErrors, FullMessageCarriesFileAndLayer) {
    try {
        parse("[1,2]");
        FAIL() << "no error";
    } catch (const cm::Error& e) {
        EXPECT_STREQ(e.what(), "shot.exr: CryptoObject: manifest must be a JSON object of names "
                               "to 8 hex digits, not an array");
    }
}

TEST(ManifestErrors, LongTokensAreShortenedInTheReason) {
    const std::string reason = parse_error("{\"a\":\"" + std::string(100000, 'x'));
    EXPECT_EQ(reason, "manifest is not valid JSON at byte 100006 (line 1, column 100007): syntax "
                      "error while parsing value - invalid string: missing closing quote; last "
                      "read: '..." + std::string(40, 'x') + "'");
}

TEST(ManifestErrors, HostileInputStaysFast) {
    const auto start = std::chrono::steady_clock::now();
    // Quote storms and deep nesting: every repair attempt must stay linear.
    EXPECT_NE(parse_error("{\"" + std::string(200000, '"')), "(no error)");
    EXPECT_NE(parse_error("{\"" + std::string(100000, '"') + "\":\"0000000\" }"), "(no error)");
    std::string colons;
    for (int i = 0; i < 50000; ++i) colons += "\" : \"00000000\" x";
    EXPECT_NE(parse_error("{\"" + colons + "}"), "(no error)");
    cm::Warnings warnings;
    EXPECT_TRUE(parse("{\"a\":" + std::string(100000, '[') + std::string(100000, ']') + "}",
                      &warnings).empty());
    EXPECT_EQ(warnings.size(), 1u);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

// ---- indexing -------------------------------------------------------------------------------

TEST(ManifestIndex, CollisionsAndNamesFor) {
    cm::Manifest m;
    m.add("a", 7);
    m.add("b", 2);
    m.add("c", 7);
    m.add("e", 1);
    m.add("d", 7);
    m.add("f", 1);
    m.add("a", 9);  // seen before: keeps 7
    EXPECT_EQ(m.size(), 6u);
    EXPECT_EQ(m.find("a"), 7u);
    EXPECT_FALSE(m.contains(9));
    EXPECT_EQ(m.names_for(7), (std::vector<std::string_view>{"a", "c", "d"}));
    EXPECT_EQ(m.names_for(2), (std::vector<std::string_view>{"b"}));
    EXPECT_TRUE(m.names_for(3).empty());
    const std::vector<cm::Collision> collisions = m.collisions();
    ASSERT_EQ(collisions.size(), 2u);
    EXPECT_EQ(collisions[0].id, 1u);
    EXPECT_EQ(collisions[0].names, (std::vector<std::string>{"e", "f"}));
    EXPECT_EQ(collisions[1].id, 7u);
    EXPECT_EQ(collisions[1].names, (std::vector<std::string>{"a", "c", "d"}));
    const cm::Manifest none;
    EXPECT_TRUE(none.collisions().empty());
    EXPECT_FALSE(none.contains(0));
    EXPECT_EQ(none.find(""), std::nullopt);
    EXPECT_TRUE(none.names_for(0).empty());
}

TEST(ManifestIndex, ToJsonRoundTrip) {
    cm::Manifest m;
    m.add("zeta", 0xdeadbeef);
    m.add("say \"hi\"", 0x40000001);
    m.add("back\\slash", 0x42c9679f);
    m.add("tab\there", 0x40000003);
    m.add("равнина", cm::id_from_name("равнина"));
    m.add("", cm::id_from_name(""));
    const std::string json = m.to_json();
    EXPECT_EQ(json, R"({"zeta":"deadbeef","say \"hi\"":"40000001","back\\slash":"42c9679f",)"
                    R"("tab\there":"40000003","равнина":"9623511e","":"00800000"})");
    cm::Warnings warnings;
    const cm::Manifest back = parse(json, &warnings);
    EXPECT_TRUE(warnings.empty());
    ASSERT_EQ(back.size(), m.size());
    for (std::size_t i = 0; i < m.size(); ++i) {
        EXPECT_EQ(back.entries()[i].name, m.entries()[i].name);
        EXPECT_EQ(back.entries()[i].id, m.entries()[i].id);
    }
    EXPECT_EQ(cm::Manifest().to_json(), "{}");
}

TEST(ManifestIndex, ToJsonRefusesInvalidUtf8) {
    cm::Manifest m;
    m.add("bad\xff", 1);
    try {
        m.to_json();
        FAIL() << "no error";
    } catch (const cm::Error& e) {
        EXPECT_EQ(e.reason(), "cannot write manifest: name \"bad\xef\xbf\xbd\" is not valid UTF-8");
    }
}

TEST(ManifestIndex, NamesWithTheSameHashStayApart) {
    // A real MurmurHash3 collision: the index must tell the names apart by their text,
    // also after it grows.
    ASSERT_EQ(cm::murmur3_32("object_8333"), cm::murmur3_32("object_48770"));
    cm::Manifest m;
    m.add("object_8333", 0x40000001);
    m.add("object_48770", 0x40000002);
    for (int i = 0; i < 1000; ++i) m.add("filler_" + std::to_string(i), 0x50000000 + i);
    EXPECT_EQ(m.find("object_8333"), 0x40000001u);
    EXPECT_EQ(m.find("object_48770"), 0x40000002u);
    const cm::Manifest parsed = parse(m.to_json());
    EXPECT_EQ(parsed.find("object_8333"), 0x40000001u);
    EXPECT_EQ(parsed.find("object_48770"), 0x40000002u);
}

TEST(ManifestIndex, LargeManifest) {
    // 200,000 names include several whose hashes (and so IDs) coincide. Speed is
    // benchmarked elsewhere.
    cm::Manifest added;
    std::string json = "{";
    for (int i = 0; i < 200000; ++i) {
        const std::string name = "object_" + std::to_string(i);
        const cm::Id id = cm::id_from_name(name);
        added.add(name, id);
        json += (i ? ",\"" : "\"") + name + "\":\"" + cm::id_to_hex(id) + "\"";
    }
    json += "}";
    const auto check = [](const cm::Manifest& m) {
        ASSERT_EQ(m.size(), 200000u);
        EXPECT_EQ(m.entries()[123456].name, "object_123456");
        for (const cm::ManifestEntry& e : m.entries()) ASSERT_EQ(m.find(e.name), e.id);
        EXPECT_EQ(m.find("object_200000"), std::nullopt);
        const std::vector<cm::Collision> collisions = m.collisions();
        EXPECT_FALSE(collisions.empty());
        std::size_t shared = 0;
        for (const cm::Collision& c : collisions) {
            shared += c.names.size();
            for (const std::string& name : c.names) EXPECT_EQ(m.find(name), c.id);
        }
        std::size_t alone = 0;
        for (const cm::ManifestEntry& e : m.entries()) alone += m.names_for(e.id).size() == 1;
        EXPECT_EQ(alone + shared, m.size());
    };
    check(added);
    check(parse(json));
}

// ---- a large manifest parsed in pieces ---------------------------------------------------
//
// Manifests of 8 MB and more are cut between entries and parsed on several threads
// (kManifestPieces). The expected entries here are the ones the test wrote, in order.

struct WrittenManifest {
    std::string json;
    std::vector<std::pair<std::string, cm::Id>> entries;  // in file order
};

// `count` entries named as renders name them (namespaced paths of 30 to 80 bytes, UTF-8,
// quotes and backslashes that JSON escapes: `a\",\"b` holds the bytes a cut looks for).
// `value` may replace entry i's JSON value (a wrong one, a nested object).
WrittenManifest written_manifest(std::size_t count,
                                 const std::function<std::optional<std::string>(std::size_t)>& value = {}) {
    WrittenManifest out;
    out.json = "{";
    for (std::size_t i = 0; i < count; ++i) {
        std::string name = fmt::format("/obj/instance{}:instances:{}", i % 977, i);
        if (i % 7 == 0) name = fmt::format("/set/caf\xc3\xa9/chair{}/leg{}", i, i % 4);
        if (i % 11 == 0) name = fmt::format("asset\",\"{}\":\"00000000\",\"x", i);
        if (i % 13 == 0) name = fmt::format("C:\\shots\\sh{}\\", i);
        const cm::Id id = cm::id_from_name(name);
        const std::optional<std::string> replaced = value ? value(i) : std::nullopt;
        out.json += (i ? "," : "") + nlohmann::json(name).dump() + ":" + replaced.value_or('"' + cm::id_to_hex(id) + '"');
        if (!replaced) out.entries.emplace_back(name, id);
    }
    out.json += "}";
    return out;
}

std::vector<std::pair<std::string, cm::Id>> entries_of(const cm::Manifest& m) {
    std::vector<std::pair<std::string, cm::Id>> out;
    for (const cm::ManifestEntry& e : m.entries()) out.emplace_back(e.name, e.id);
    return out;
}

std::vector<std::string> piece_reports(const cm::AcceleratorLog& log) {
    std::vector<std::string> out;
    for (const cm::AcceleratorReport& r : log.reports(cm::kManifestPieces)) out.push_back(r.text());
    return out;
}

TEST(ManifestPieces, LargeManifestParsesInPiecesAsWritten) {
    const WrittenManifest written = written_manifest(220000);
    ASSERT_GT(written.json.size(), 8u << 20);
    cm::AcceleratorLog log;
    const cm::Manifest m = cm::Manifest::parse(written.json, kFile, kType, nullptr, 2);
    EXPECT_EQ(piece_reports(log), std::vector<std::string>{"manifest-pieces: used"});
    EXPECT_EQ(entries_of(m), written.entries);
    EXPECT_EQ(m.find("asset\",\"110\":\"00000000\",\"x"), cm::id_from_name("asset\",\"110\":\"00000000\",\"x"));
    EXPECT_EQ(m.find("/set/caf\xc3\xa9/chair7/leg3"), cm::id_from_name("/set/caf\xc3\xa9/chair7/leg3"));
}

TEST(ManifestPieces, OneThreadParsesWholeAndSaysSo) {
    const WrittenManifest written = written_manifest(220000);
    cm::AcceleratorLog log;
    const cm::Manifest m = cm::Manifest::parse(written.json, kFile, kType, nullptr, 1);
    EXPECT_EQ(piece_reports(log),
              std::vector<std::string>{"manifest-pieces: declined (one-thread): one thread was given: parsed whole"});
    EXPECT_EQ(entries_of(m), written.entries);
}

TEST(ManifestPieces, SmallManifestIsParsedWholeWithoutAReport) {
    const WrittenManifest written = written_manifest(1000);
    cm::AcceleratorLog log;
    EXPECT_EQ(entries_of(cm::Manifest::parse(written.json, kFile, kType, nullptr, 2)), written.entries);
    EXPECT_TRUE(piece_reports(log).empty());
}

TEST(ManifestPieces, WarningsComeInFileOrderFromEveryPiece) {
    // Wrong values early, in the middle and late: skipped with warnings, as a whole parse does.
    const auto wrong = [](std::size_t i) -> std::optional<std::string> {
        if (i == 5 || i == 110001 || i == 219990) return fmt::format("\"bad{}\"", i);
        return std::nullopt;
    };
    const WrittenManifest written = written_manifest(220000, wrong);
    cm::Warnings warnings;
    cm::AcceleratorLog log;
    const cm::Manifest m = cm::Manifest::parse(written.json, kFile, kType, &warnings, 2);
    EXPECT_EQ(piece_reports(log), std::vector<std::string>{"manifest-pieces: used"});
    EXPECT_EQ(entries_of(m), written.entries);
    EXPECT_EQ(messages(warnings),
              (std::vector<std::string>{
                  R"(manifest entry "/obj/instance5:instances:5": value "bad5" is not 8 hex digits; skipped)",
                  R"(manifest entry "/obj/instance577:instances:110001": value "bad110001" is not 8 hex digits; skipped)",
                  R"(manifest entry "/obj/instance165:instances:219990": value "bad219990" is not 8 hex digits; skipped)"}));
}

TEST(ManifestPieces, ACutInsideANestedValueParsesWhole) {
    // Entry 1000's value is an object of 8 MB, over the middle of the text: the cut found
    // there lies inside it, so a piece does not parse alone, and the whole text is parsed.
    std::string nested = "{";
    for (int k = 0; k < 400000; ++k) nested += fmt::format("{}\"k{}\":\"0000000{}\"", k ? "," : "", k, k % 10);
    nested += "}";
    const WrittenManifest written =
        written_manifest(60000, [&](std::size_t i) { return i == 1000 ? std::optional(nested) : std::nullopt; });
    ASSERT_GT(written.json.size(), 8u << 20);
    cm::Warnings warnings;
    cm::AcceleratorLog log;
    const cm::Manifest m = cm::Manifest::parse(written.json, kFile, kType, &warnings, 2);
    const std::vector<std::string> reports = piece_reports(log);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_TRUE(reports[0].starts_with("manifest-pieces: declined (piece-unparsed): piece 1 of 2 (bytes 0 to "))
        << reports[0];
    EXPECT_EQ(entries_of(m), written.entries);
    EXPECT_EQ(messages(warnings),
              std::vector<std::string>{R"(manifest entry "/obj/instance23:instances:1000": value {...} is not 8 hex digits; skipped)"});
}

TEST(ManifestPieces, AnErrorInALaterPieceNamesItsPlaceInTheWholeText) {
    WrittenManifest written = written_manifest(220000);
    // A raw control byte (never valid in a JSON string, and no repair's business) in the name
    // of entry 165001, three quarters in.
    const std::size_t bad = written.json.find("\"/obj/instance865:instances:165001\"") + 1;
    ASSERT_GT(bad, written.json.size() * 7 / 10);
    written.json[bad] = '\x01';
    cm::AcceleratorLog log;
    try {
        cm::Manifest::parse(written.json, kFile, kType, nullptr, 2);
        ADD_FAILURE() << "no error";
    } catch (const cm::Error& e) {
        EXPECT_TRUE(e.reason().starts_with(fmt::format("manifest is not valid JSON at byte {} (line 1, column {}): ",
                                                       bad, bad + 1)))
            << e.reason();
    }
    const std::vector<std::string> reports = piece_reports(log);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_TRUE(reports[0].starts_with("manifest-pieces: declined (piece-unparsed): piece 2 of 2")) << reports[0];
}

TEST(ManifestPieces, RepairsOfLargeManifestsAreThoseOfAWholeParse) {
    // Arnold's trailing comma is taken off before the cut: the pieces parse, and it is reported.
    WrittenManifest arnold = written_manifest(220000);
    arnold.json.insert(arnold.json.size() - 1, ",");
    cm::Warnings warnings;
    {
        cm::AcceleratorLog log;
        EXPECT_EQ(entries_of(cm::Manifest::parse(arnold.json, kFile, kType, &warnings, 2)), arnold.entries);
        EXPECT_EQ(piece_reports(log), std::vector<std::string>{"manifest-pieces: used"});
    }
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_TRUE(warnings[0].message.starts_with("manifest has a trailing comma")) << warnings[0].message;

    // Raw hashes (Blender) in every piece: the exponent fix is counted over all of them.
    std::string raw = "{";
    std::size_t fixed = 0;
    for (std::size_t i = 0; i < 220000; ++i) {
        const std::string name = fmt::format("/obj/instance{}:instances:{}", i % 977, i);
        const std::uint32_t hash = cm::murmur3_32(name);
        fixed += cm::apply_exponent_fix(hash) != hash;
        raw += (i ? ",\"" : "\"") + name + "\":\"" + fmt::format("{:08x}", hash) + "\"";
    }
    raw += "}";
    ASSERT_GT(fixed, 0u);
    cm::AcceleratorLog log;
    EXPECT_EQ(cm::Manifest::parse(raw, kFile, kType, nullptr, 2).exponent_fixed_count(), fixed);
    EXPECT_EQ(piece_reports(log), std::vector<std::string>{"manifest-pieces: used"});
}

TEST(ManifestPieces, UnescapedQuotesDeclineThePiecesAndAreRepairedWhole) {
    // A writer that does not escape '"' (entry 150000's name): no piece of it parses, and the
    // whole-text repair escapes the quotes, as for a small manifest.
    WrittenManifest written = written_manifest(220000);
    const std::string name = "\"/obj/instance519:instances:150000\"";
    const std::size_t at = written.json.find(name);
    ASSERT_NE(at, std::string::npos);
    written.json.replace(at, name.size(), "\"/obj/\"quoted\"/150000\"");
    cm::Warnings warnings;
    cm::AcceleratorLog log;
    const cm::Manifest m = cm::Manifest::parse(written.json, kFile, kType, &warnings, 2);
    EXPECT_EQ(m.size(), written.entries.size());
    EXPECT_TRUE(m.find("/obj/\"quoted\"/150000").has_value());
    const std::vector<std::string> reports = piece_reports(log);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_TRUE(reports[0].starts_with("manifest-pieces: declined (piece-unparsed)")) << reports[0];
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_TRUE(warnings[0].message.starts_with("manifest has unescaped double quotes in 1 name")) << warnings[0].message;
}

// ---- sidecar paths --------------------------------------------------------------------------

TEST(SidecarPath, AcceptsPathsInsideTheImageFolder) {
    const TempDir dir;
    const fs::path exr = dir.path() / "shot.1001.exr";
    const fs::path real = fs::canonical(dir.path());
    EXPECT_EQ(cm::resolve_sidecar_path(exr, "x.json", kType), real / "x.json");
    EXPECT_EQ(cm::resolve_sidecar_path(exr, "sub/x.json", kType), real / "sub/x.json");
    EXPECT_EQ(cm::resolve_sidecar_path(exr, "sub\\x.json", kType), real / "sub/x.json");
    EXPECT_EQ(cm::resolve_sidecar_path(exr, "./x.json", kType), real / "x.json");
    // A symlink that stays inside is fine.
    dir.write("data/real.json", "{}");
    fs::create_symlink("data/real.json", dir.path() / "link.json");
    EXPECT_EQ(cm::resolve_sidecar_path(exr, "link.json", kType), real / "data/real.json");
}

TEST(SidecarPath, BareExrNameMeansTheCurrentFolder) {
    EXPECT_EQ(cm::resolve_sidecar_path("shot.exr", "x.json", kType),
              fs::canonical(fs::current_path()) / "x.json");
}

TEST(SidecarPath, RefusesPathsThatLeaveTheFolder) {
    const TempDir dir;
    const fs::path exr = dir.path() / "shot.exr";
    EXPECT_EQ(refusal(exr, ""), "sidecar manifest path is empty; refused");
    EXPECT_EQ(refusal(exr, "/etc/x.json"),
              R"(sidecar manifest path "/etc/x.json" is absolute; refused)");
    EXPECT_EQ(refusal(exr, "C:/x.json"),
              R"(sidecar manifest path "C:/x.json" is absolute; refused)");
    EXPECT_EQ(refusal(exr, "c:x.json"), R"(sidecar manifest path "c:x.json" is absolute; refused)");
    EXPECT_EQ(refusal(exr, "C:\\x.json"),
              R"(sidecar manifest path "C:\\x.json" is absolute; refused)");
    EXPECT_EQ(refusal(exr, "\\\\server\\share\\x.json"),
              R"(sidecar manifest path "\\\\server\\share\\x.json" is absolute; refused)");
    EXPECT_EQ(refusal(exr, "../x.json"),
              R"(sidecar manifest path "../x.json" leaves the image's folder; refused)");
    EXPECT_EQ(refusal(exr, "sub/../../x.json"),
              R"(sidecar manifest path "sub/../../x.json" leaves the image's folder; refused)");
    EXPECT_EQ(refusal(exr, "sub/../x.json"),
              R"(sidecar manifest path "sub/../x.json" leaves the image's folder; refused)");
    EXPECT_EQ(refusal(exr, "..\\x.json"),
              R"(sidecar manifest path "..\\x.json" leaves the image's folder; refused)");
    EXPECT_EQ(refusal(exr, ".."),
              R"(sidecar manifest path ".." leaves the image's folder; refused)");
    EXPECT_EQ(refusal(exr, std::string_view("x\0.json", 7)),
              "sidecar manifest path \"x\\u0000.json\" contains a NUL byte; refused");
}

TEST(SidecarPath, RefusesSymlinksOutOfTheFolder) {
    const TempDir outside;
    const TempDir dir;
    const fs::path secret = outside.write("secret.json", "{}");
    fs::create_symlink(secret, dir.path() / "link.json");
    fs::create_symlink(outside.path(), dir.path() / "linkdir");
    const fs::path exr = dir.path() / "shot.exr";
    EXPECT_EQ(refusal(exr, "link.json"),
              R"(sidecar manifest path "link.json" leads out of the image's folder through a )"
              "symlink; refused");
    EXPECT_EQ(refusal(exr, "linkdir/secret.json"),
              R"(sidecar manifest path "linkdir/secret.json" leads out of the image's folder )"
              "through a symlink; refused");
    EXPECT_EQ(refusal(exr, "linkdir/missing.json"),
              R"(sidecar manifest path "linkdir/missing.json" leads out of the image's folder )"
              "through a symlink; refused");
}

TEST(SidecarPath, FolderReachedThroughASymlinkIsFine) {
    const TempDir dir;
    dir.write("renders/x.json", "{}");
    fs::create_symlink(dir.path() / "renders", dir.path() / "alias");
    EXPECT_EQ(cm::resolve_sidecar_path(dir.path() / "alias/shot.exr", "x.json", kType),
              fs::canonical(dir.path() / "renders/x.json"));
}

// ---- loading --------------------------------------------------------------------------------

TEST(SidecarLoad, ReportsMissingAndDirectories) {
    const TempDir dir;
    const auto load_error = [](const fs::path& path) -> std::string {
        try {
            cm::load_sidecar_manifest(path, kType);
        } catch (const cm::Error& e) {
            EXPECT_EQ(e.file(), path.string());
            EXPECT_EQ(e.type(), kType);
            return e.what();
        }
        return "(no error)";
    };
    const fs::path missing = dir.path() / "missing.json";
    EXPECT_EQ(load_error(missing), missing.string() +
                                       ": CryptoObject: cannot read sidecar manifest: No such file "
                                       "or directory");
    fs::create_directories(dir.path() / "folder.json");
    EXPECT_EQ(load_error(dir.path() / "folder.json"),
              (dir.path() / "folder.json").string() +
                  ": CryptoObject: sidecar manifest is a directory, not a file");
}

TEST(SidecarLoad, ErrorsAndWarningsNameTheSidecar) {
    const TempDir dir;
    const fs::path broken = dir.write("broken.json", "{\"a\":\"00000001\"\n\"b\"}");
    try {
        cm::load_sidecar_manifest(broken, kType);
        FAIL() << "no error";
    } catch (const cm::Error& e) {
        EXPECT_EQ(e.file(), broken.string());
        EXPECT_EQ(e.reason(), "manifest is not valid JSON at byte 18 (line 2, column 3): syntax "
                              "error while parsing object - unexpected string literal; expected "
                              "'}'");
    }
    const fs::path empty = dir.write("empty.json", "");
    try {
        cm::load_sidecar_manifest(empty, kType);
        FAIL() << "no error";
    } catch (const cm::Error& e) {
        EXPECT_EQ(e.reason(), "manifest is empty");
    }
    cm::Warnings warnings;
    const fs::path odd = dir.write("odd.json", R"({"a":"1"})");
    EXPECT_TRUE(cm::load_sidecar_manifest(odd, kType, &warnings).empty());
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0].file, odd.string());
    EXPECT_EQ(warnings[0].type, kType);
}
