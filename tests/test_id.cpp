#include <cryptomatte/id.h>
#include "metadata.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace cryptomatte;

namespace {

// 12 significant digits, as INTEROP.md and the spec print the vectors.
std::string g12(float value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.12g", static_cast<double>(value));
    return buffer;
}

}  // namespace

TEST(Murmur3, SpecVectors) {
    EXPECT_EQ(murmur3_32("torus"), 4053562365u);
    EXPECT_EQ(murmur3_32("torus"), 0xf19c73fdu);
    EXPECT_EQ(murmur3_32("равнина"), 2518896926u);
    EXPECT_EQ(murmur3_32("равнина"), 0x9623511eu);
    EXPECT_EQ(murmur3_32(""), 0u);
}

TEST(Murmur3, TailLengths) {
    // Every tail length (0..3 bytes past a block); reference values from the canonical
    // MurmurHash3_x86_32 with seed 0.
    EXPECT_EQ(murmur3_32("a"), 0x3c2569b2u);
    EXPECT_EQ(murmur3_32("ab"), 0x9bbfd75fu);
    EXPECT_EQ(murmur3_32("abc"), 0xb3dd93fau);
    EXPECT_EQ(murmur3_32("abcd"), 0x43ed676au);
    EXPECT_EQ(murmur3_32("abcde"), 0xe89b9af6u);
    EXPECT_EQ(murmur3_32("hello"), 0x248bfa47u);
}

TEST(Id, FloatVectors) {
    EXPECT_EQ(g12(id_to_float(id_from_name("torus"))), "-1.54943624832e+30");
    EXPECT_EQ(g12(id_to_float(id_from_name("равнина"))), "-1.31926312124e-25");
    EXPECT_EQ(g12(id_to_float(id_from_name("hello"))), "6.07056271024e-17");
    EXPECT_EQ(g12(id_to_float(id_from_name("cube"))), "-4.08461912519e+15");
    EXPECT_EQ(g12(id_to_float(id_from_name("sphere"))), "2.79018604383e+15");
    EXPECT_EQ(g12(id_to_float(id_from_name("plane"))), "3.66557617593e-11");
    EXPECT_EQ(g12(id_to_float(id_from_name("mädchen"))), "6.23612982116e+25");
    EXPECT_EQ(g12(uint32_to_float32(4053562365u)), "-1.54943624832e+30");
}

TEST(Id, ExponentEdgeCases) {
    EXPECT_EQ(murmur3_32("obj45"), 0x00734d5cu);
    EXPECT_EQ(id_from_name("obj45"), 0x00f34d5cu);
    EXPECT_EQ(murmur3_32("obj520"), 0x7fbb01edu);
    EXPECT_TRUE(std::isnan(id_to_float(0x7fbb01edu)));
    EXPECT_EQ(id_from_name("obj520"), 0x7f3b01edu);
    EXPECT_TRUE(std::isfinite(id_to_float(id_from_name("obj520"))));
    // The empty name is not the background.
    EXPECT_EQ(id_from_name(""), 0x00800000u);
    EXPECT_NE(id_from_name(""), kBackgroundId);
    // Idempotent: fixed bits stay fixed, ordinary bits are untouched.
    EXPECT_EQ(apply_exponent_fix(0x00f34d5cu), 0x00f34d5cu);
    EXPECT_EQ(apply_exponent_fix(0xf19c73fdu), 0xf19c73fdu);
    EXPECT_EQ(apply_exponent_fix(0xff800000u), 0xff000000u);
}

TEST(Id, Hex) {
    EXPECT_EQ(id_to_hex(0x42c9679fu), "42c9679f");
    EXPECT_EQ(id_to_hex(0x00800000u), "00800000");
    EXPECT_EQ(parse_hex32("42c9679f"), 0x42c9679fu);
    EXPECT_EQ(parse_hex32("42C9679F"), 0x42c9679fu);
    EXPECT_EQ(parse_hex32("4fda530c"), 0x4fda530cu);
    EXPECT_FALSE(parse_hex32("42c9679"));
    EXPECT_FALSE(parse_hex32("42c9679f0"));
    EXPECT_FALSE(parse_hex32("42c9679g"));
    EXPECT_FALSE(parse_hex32("0x42c967"));
}

TEST(Id, FloatIds) {
    EXPECT_EQ(parse_float_id("<1.2e-5>"), id_from_float(1.2e-5f));
    EXPECT_EQ(parse_float_id("1.2e-5"), id_from_float(1.2e-5f));
    EXPECT_EQ(parse_float_id("<123.45>"), id_from_float(123.45f));
    EXPECT_EQ(parse_float_id("+2"), id_from_float(2.0f));
    EXPECT_EQ(parse_float_id("<-1.54943624832e+30>"), id_from_name("torus"));
    EXPECT_FALSE(parse_float_id("<abc>"));
    EXPECT_FALSE(parse_float_id("<>"));
    EXPECT_FALSE(parse_float_id("<inf>"));
    EXPECT_FALSE(parse_float_id("<nan>"));
    EXPECT_FALSE(parse_float_id("<1e39>"));  // overflows float
    EXPECT_FALSE(parse_float_id("< 1>"));
    EXPECT_FALSE(parse_float_id("<1 >"));
    // Printing and reading back keeps every bit.
    for (const char* name : {"torus", "hello", "obj45", "obj520", "mädchen"})
        EXPECT_EQ(parse_float_id(format_float_id(id_from_name(name))), id_from_name(name)) << name;
    EXPECT_EQ(format_float_id(id_from_float(123.45f)), "<123.449996948>");
}

TEST(Metadata, KeyForTypeName) {
    // The first 7 hex digits of the converted hash of the type name.
    EXPECT_EQ(metadata_key_for("torus"), "f19c73f");
    EXPECT_EQ(metadata_key_for("CryptoObject").size(), 7u);
}
