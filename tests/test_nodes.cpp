// The node library: parameters, Preview, Keyer (with the Nuke picker), Decryptomatte and
// Encryptomatte, on synthetic frames with known ranks and on the bundled samples.
#include "support/fixtures.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/frame.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/node.h>
#include <cryptomatte/nodes/decryptomatte.h>
#include <cryptomatte/nodes/encryptomatte.h>
#include <cryptomatte/nodes/keyer.h>
#include <cryptomatte/nodes/preview_node.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

// 8x6: left half a 0.75 / b 0.25; right half b 1.0; bottom row c 0.5 / background 0.5.
// Rank 2 at (0,0) holds an ID that is not in the manifest.
Frame standard_frame(const TempDir& dir) {
    SyntheticExr spec;
    spec.pixel = [](int x, int y) -> RankList {
        if (y == 5) return {{kC, 0.5f}, {kBackgroundId, 0.5f}};
        if (x == 0 && y == 0) return {{kA, 0.5f}, {kB, 0.25f}, {id_from_float(123.45f), 0.25f}};
        if (x < 4) return {{kA, 0.75f}, {kB, 0.25f}};
        return {{kB, 1.0f}};
    };
    spec.with_metadata(manifest_of({"a", "b", "c"}));
    write_exr(dir / "s.exr", spec);
    return load_frame(CryptomatteFile::open(dir / "s.exr"));
}

double channel_sum(const Frame& f, const std::string& channel) {
    return f.image.sum(*f.image.find_channel(channel));
}

}  // namespace

TEST(Parameters, DefaultsValidationAndJson) {
    Keyer keyer;
    Parameters& p = keyer.parameters();
    EXPECT_EQ(p.get_string("output_channel"), "A");
    EXPECT_EQ(p.get_string("preview"), "colors");
    EXPECT_FALSE(p.get_bool("clamp"));
    EXPECT_EQ(error_text([&] { p.set("preview", std::string("sepia")); }),
              "parameter 'preview': 'sepia' is not one of: colors, edges, none");
    EXPECT_EQ(error_text([&] { p.set("clamp", 3); }), "parameter 'clamp': expected bool, got int");
    EXPECT_EQ(error_text([&] { p.set("colour", true); }),
              "parameter 'colour': unknown parameter (known: layer, matte_list, output_channel, "
              "preview, matte_only, single_selection, remove_channels, unpremultiply, clamp)");
    Encryptomatte encrypt;
    EXPECT_EQ(error_text([&] { encrypt.parameters().set("ranks", 0); }),
              "parameter 'ranks': 0 is outside [1, 64]");
    encrypt.parameters().set_from_text("ranks", "8");
    EXPECT_EQ(encrypt.parameters().get_int("ranks"), 8);
    EXPECT_EQ(error_text([&] { encrypt.parameters().set_from_text("ranks", "8x"); }),
              "parameter 'ranks': '8x' is not an integer");

    p.from_json(R"({"matte_list": "bunny*", "clamp": true, "preview": "edges"})", "k.json");
    EXPECT_EQ(p.get_string("matte_list"), "bunny*");
    EXPECT_TRUE(p.get_bool("clamp"));
    EXPECT_EQ(error_text([&] { p.from_json(R"({"clmap": true})", "k.json"); }).rfind(
                  "k.json: parameter 'clmap': unknown parameter", 0),
              0u);
    EXPECT_EQ(error_text([&] { p.from_json("[1]", "k.json"); }), "k.json: parameters must be a JSON object");
    Keyer copy;
    copy.parameters().from_json(p.to_json());
    EXPECT_EQ(copy.parameters().to_json(), p.to_json());
}

TEST(Nodes, Registry) {
    EXPECT_EQ(node_types(), (std::vector<std::string>{"Keyer", "Decryptomatte", "Encryptomatte", "Preview"}));
    for (const std::string& t : node_types()) EXPECT_EQ(create_node(t)->type_name(), t);
    EXPECT_EQ(error_text([] { create_node("Blur"); }),
              "unknown node type 'Blur' (known: Keyer, Decryptomatte, Encryptomatte, Preview)");
    Encryptomatte e;
    const Frame f;
    const Frame* one[] = {&f};
    EXPECT_EQ(error_text([&] { e.evaluate(one); }),
              "Encryptomatte: expects 2 inputs (image, matte), got 1");
}

TEST(Preview, PaletteIsTheGizmosFmodExactly) {
    // preview_color computes fmod(v, 0.25) without fmodf; every exponent and many mantissas
    // must give fmodf's bits.
    std::mt19937 rng(7);
    int compared = 0;
    for (int i = 0; i < 1'000'000; ++i) {
        const Id id = rng();
        int exponent = 0;
        const float mantissa = std::frexp(std::fabs(id_to_float(id)), &exponent);
        const auto colour = preview_color(id);
        const float factors[3] = {1.0f, 16.0f, 64.0f};
        for (int c = 0; c < 3; ++c) {
            const float expected = std::fmod(mantissa * factors[c], 0.25f);
            if (std::isnan(expected)) {
                EXPECT_TRUE(std::isnan(colour[c])) << id;
                continue;
            }
            ASSERT_EQ(std::memcmp(&colour[c], &expected, sizeof(float)), 0) << id << " channel " << c;
            ++compared;
        }
    }
    EXPECT_GT(compared, 2'900'000);
}

TEST(Preview, NukePalette) {
    const auto a = preview_color(kA);  // 0.010096 = 0.646 * 2^-6
    EXPECT_NEAR(a[0], 0.146144032, 1e-6);
    EXPECT_NEAR(a[1], 0.088304520, 1e-6);
    EXPECT_NEAR(a[2], 0.103218079, 1e-6);
    const auto b = preview_color(kB);  // negative IDs use |id|
    EXPECT_NEAR(b[0], 0.119110286, 1e-6);
    EXPECT_NEAR(b[1], 0.155764580, 1e-6);
    EXPECT_NEAR(b[2], 0.123058319, 1e-6);

    TempDir dir;
    const Frame frame = standard_frame(dir);
    const RankImage& ranks = *frame.cryptomatte("").ranks;
    const FloatImage colours = compute_preview(ranks, PreviewMode::Colors);
    EXPECT_NEAR(colours.at(1, 1, 0), 0.75 * a[0] + 0.25 * b[0], 1e-6);
    EXPECT_NEAR(colours.at(5, 1, 2), b[2], 1e-6);
    const FloatImage edges = compute_preview(ranks, PreviewMode::Edges);
    EXPECT_NEAR(edges.at(1, 1, 0), 0.5 * (0.75 * a[0] + 0.25 * b[0]) + 0.5, 1e-6);  // e = 2 * 0.25
    EXPECT_NEAR(edges.at(5, 1, 0), b[0], 1e-6);  // rank 1 empty: no edge
    const IdSet selected{kB};
    const FloatImage highlighted = compute_preview(ranks, PreviewMode::Colors, &selected);
    EXPECT_FLOAT_EQ(highlighted.at(5, 1, 0), 1.0f);  // fully selected: R and G at 1
    EXPECT_FLOAT_EQ(highlighted.at(5, 1, 1), 1.0f);
    EXPECT_NEAR(highlighted.at(5, 1, 2), b[2], 1e-6);
}

// Issue 16: ranks and manifests are loaded once and shared read-only; nothing in between copies them.
TEST(Frame, TypesShareTheirRanksAndManifests) {
    TempDir dir;
    SyntheticExr spec;
    spec.pixel = [](int x, int) -> RankList { return {{x < 4 ? kA : kB, 1.0f}}; };
    spec.with_metadata(manifest_of({"a", "b"}));
    write_exr(dir / "s.exr", spec);
    const CryptomatteFile file = CryptomatteFile::open(dir / "s.exr");
    const Frame frame = load_frame(file);
    const LoadedType& loaded = frame.cryptomatte("");
    ASSERT_TRUE(loaded.ranks && loaded.manifest);
    EXPECT_EQ(loaded.manifest, file.type("").manifest);  // the file's, not a copy
    FrameLoadOptions again;
    again.decoded = {loaded};
    EXPECT_EQ(load_frame(file, again).cryptomatte("").ranks, loaded.ranks);  // not decoded again

    const Frame copy = frame;
    EXPECT_EQ(copy.cryptomatte("").ranks, loaded.ranks);
    Keyer keyer;
    keyer.parameters().set("matte_list", std::string("a"));
    const Frame keyed = keyer.evaluate(frame);
    EXPECT_EQ(keyed.cryptomatte("").ranks, loaded.ranks);
    EXPECT_EQ(keyed.cryptomatte("").manifest, loaded.manifest);

    // Encryptomatte makes new ranks and a new manifest, and leaves the input's as they were.
    Frame matte;
    matte.image = FloatImage(frame.display_window(), frame.display_window(), {"A"});
    Encryptomatte encrypt;
    encrypt.parameters().set("layer", loaded.name);
    encrypt.parameters().set("name", std::string("hero"));
    const Frame* inputs[] = {&frame, &matte};
    const Frame encrypted = encrypt.evaluate(inputs);
    EXPECT_NE(encrypted.cryptomatte("").ranks, loaded.ranks);
    EXPECT_NE(encrypted.cryptomatte("").manifest, loaded.manifest);
    EXPECT_EQ(loaded.manifest->size(), 2u);
    EXPECT_EQ(encrypted.cryptomatte("").manifest->size(), 3u);
}

TEST(Keyer, MatteIntoChannelWithPreview) {
    TempDir dir;
    const Frame frame = standard_frame(dir);
    Keyer keyer;
    keyer.parameters().set("matte_list", std::string("a"));
    const Frame out = keyer.evaluate(frame);
    EXPECT_DOUBLE_EQ(channel_sum(out, "A"), 0.5 + 19 * 0.75);
    ASSERT_TRUE(out.image.find_channel("R"));
    EXPECT_EQ(out.cryptomattes.size(), 1u);
    // Highlighted: G pushed toward 1 by the matte, 0.75 there.
    const float g = 0.75f * preview_color(kA)[1] + 0.25f * preview_color(kB)[1];
    EXPECT_NEAR(out.image.at(1, 1, *out.image.find_channel("G")), g + (1 - g) * 0.75f, 1e-6);

    keyer.parameters().set("output_channel", std::string("matte"));
    keyer.parameters().set("preview", std::string("none"));
    keyer.parameters().set("remove_channels", true);
    const Frame plain = keyer.evaluate(frame);
    EXPECT_EQ(plain.image.channels, std::vector<std::string>{"matte"});
    EXPECT_TRUE(plain.cryptomattes.empty());

    keyer.parameters().set("matte_only", true);
    const Frame matte_only = keyer.evaluate(frame);
    EXPECT_DOUBLE_EQ(channel_sum(matte_only, "R"), channel_sum(matte_only, "matte"));

    // A region gives just that tile.
    const Frame tile = keyer.evaluate(frame, Box{0, 0, 1, 1});
    EXPECT_EQ(tile.image.window.width(), 2);
    EXPECT_DOUBLE_EQ(channel_sum(tile, "matte"), 0.5 + 3 * 0.75);
}

TEST(Keyer, UnpremultiplyAndClamp) {
    TempDir dir;
    Frame frame = standard_frame(dir);
    frame.image = FloatImage(frame.cryptomatte("").ranks->window(), frame.display_window(), {"A"});
    std::fill(frame.image.pixels.begin(), frame.image.pixels.end(), 0.5f);
    frame.image.pixels[frame.image.index(7, 0)] = 0.0f;
    Keyer keyer;
    keyer.parameters().from_json(R"({"matte_list": "b", "unpremultiply": true, "preview": "none",
                                     "output_channel": "M"})");
    const Frame out = keyer.evaluate(frame);
    EXPECT_FLOAT_EQ(out.image.at(1, 1, *out.image.find_channel("M")), 0.5f);  // 0.25 / 0.5
    EXPECT_FLOAT_EQ(out.image.at(5, 1, *out.image.find_channel("M")), 2.0f);  // 1 / 0.5
    EXPECT_FLOAT_EQ(out.image.at(7, 0, *out.image.find_channel("M")), 1.0f);  // alpha 0: as is
    keyer.parameters().set("clamp", true);
    EXPECT_FLOAT_EQ(keyer.evaluate(frame).image.at(5, 1, 1), 1.0f);
    frame.image = FloatImage();
    EXPECT_EQ(error_text([&] { keyer.evaluate(frame); }),
              (dir / "s.exr").string() + ": CryptoObject: unpremultiply needs an alpha channel A in the input");
    // Selection warnings name the file and type as they are made.
    Warnings warnings;
    keyer.parameters().set("matte_list", std::string("zz*"));
    keyer.selection(frame, &warnings);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0].text(), (dir / "s.exr").string() + ": CryptoObject: zz* matches no name in the manifest");
}

TEST(Keyer, PickWalksTheRanksLikeNuke) {
    TempDir dir;
    const Frame frame = standard_frame(dir);
    Keyer keyer;
    using Action = Keyer::PickAction;
    EXPECT_EQ(keyer.pick(frame, 0, 0, Action::Add)->text, "a");
    EXPECT_EQ(keyer.pick(frame, 0, 0, Action::Add)->text, "b");  // a taken: the next rank
    const auto unnamed = keyer.pick(frame, 0, 0, Action::Add);   // not in the manifest
    ASSERT_TRUE(unnamed);
    EXPECT_EQ(unnamed->kind, MatteEntry::Kind::Id);
    EXPECT_EQ(keyer.parameters().get_string("matte_list"), "a, b, <123.449996948>");
    EXPECT_FALSE(keyer.pick(frame, 0, 0, Action::Add));  // nothing left to add
    EXPECT_EQ(keyer.pick(frame, 0, 0, Action::Remove)->text, "a");
    EXPECT_EQ(keyer.parameters().get_string("matte_list"), "b, <123.449996948>");
    EXPECT_FALSE(keyer.pick(frame, 0, 5, Action::Remove));  // c is not selected; bg never picked
    EXPECT_FALSE(keyer.pick(frame, 50, 50, Action::Add));    // outside the image

    keyer.parameters().set("single_selection", true);
    keyer.pick(frame, 0, 5, Action::Add);
    EXPECT_EQ(keyer.parameters().get_string("matte_list"), "c");

    // Removing a name selected through a pattern excludes it.
    keyer.parameters().set("single_selection", false);
    keyer.parameters().set("matte_list", std::string("*"));
    keyer.pick(frame, 5, 1, Action::Remove);
    EXPECT_EQ(keyer.parameters().get_string("matte_list"), "*, -b");
    EXPECT_EQ(keyer.selection(frame), (IdSet{kA, kC}));
}

TEST(Decryptomatte, PlanAndChannels) {
    EXPECT_EQ(sanitize_channel_name("has_*_asterisk"), "has___asterisk");
    EXPECT_EQ(sanitize_channel_name("/obj/box:polygons:1"), "_obj_box_polygons_1");
    EXPECT_EQ(sanitize_channel_name("2d"), "_2d");
    EXPECT_EQ(sanitize_channel_name(""), "_");

    Manifest manifest;
    for (const char* n : {"has_*_asterisk", "has_?_asterisk", "sphere_?_2", "has_n_asterisk"})
        manifest.add(n, id_from_name(n));
    Decryptomatte d;
    d.parameters().set("matte_list", std::string("has_*, -has_n*, <123.45>"));
    const auto channels = d.plan(manifest);
    ASSERT_EQ(channels.size(), 3u);
    // Sanitised names that collide both get their ID.
    EXPECT_EQ(channels[0].channel, "has___asterisk_" + id_to_hex(id_from_name("has_*_asterisk")));
    EXPECT_EQ(channels[0].name, "has_*_asterisk");
    EXPECT_EQ(channels[1].channel, "has___asterisk_" + id_to_hex(id_from_name("has_?_asterisk")));
    EXPECT_EQ(channels[1].name, "has_?_asterisk");
    EXPECT_EQ(channels[2].channel, "id_" + id_to_hex(id_from_float(123.45f)));
    EXPECT_EQ(channels[2].ids, IdSet{id_from_float(123.45f)});
    // Only exclusions: a channel for every other name, as the matte of the list selects them.
    d.parameters().set("matte_list", std::string("-has_n*"));
    const auto but_one = d.plan(manifest);
    ASSERT_EQ(but_one.size(), 3u);
    EXPECT_EQ(but_one[0].name, "has_*_asterisk");
    EXPECT_EQ(but_one[2].name, "sphere_?_2");
    d.parameters().set("matte_list", std::string());
    EXPECT_EQ(error_text([&] { d.plan(manifest); }),
              "Decryptomatte: nothing selected; give a matte list or all");
    d.parameters().set("all", true);
    EXPECT_EQ(d.plan(manifest).size(), 4u);

    // A name that sanitises to no letter or digit is told apart by its ID; a prefix goes first.
    Manifest cyrillic;
    cyrillic.add("кролик", id_from_name("кролик"));
    cyrillic.add("box", id_from_name("box"));
    d.parameters().set("prefix", std::string("matte."));
    const auto named = d.plan(cyrillic);
    ASSERT_EQ(named.size(), 2u);
    EXPECT_EQ(named[0].stem, "_" + id_to_hex(id_from_name("кролик")));
    EXPECT_EQ(named[0].channel, "matte._" + id_to_hex(id_from_name("кролик")));
    EXPECT_EQ(named[1].channel, "matte.box");
    d.parameters().set("prefix", std::string("a b"));
    EXPECT_EQ(error_text([&] { d.plan(cyrillic); }),
              "Decryptomatte: the channel prefix 'a b' may hold only letters, digits, '_' and '.'");
}

TEST(Decryptomatte, EveryNameOnCornellBox) {
    const fs::path sample = fs::path(CRYPTOMATTE_SOURCE_DIR) / "samples/psyop/cornellBox_CryptoWildcard.0001.exr";
    const auto file = CryptomatteFile::open(sample);
    const Frame frame = load_frame(file);
    EXPECT_EQ(frame.image.channels.size(), 50u - 12u - 4u);  // not the ranks, not the preview
    EXPECT_EQ(frame.image.metadata.count("cryptomatte/2ae4678/name"), 0u);
    EXPECT_EQ(frame.image.metadata.at("vrayInfo/camera"), "RENDER_CAM");
    Decryptomatte d;
    d.parameters().set("all", true);
    const Frame out = d.evaluate(frame);
    ASSERT_EQ(out.image.channels.size(), 7u);
    EXPECT_NEAR(channel_sum(out, "has_n_asterisk"), 105228.7475, 1e-3);
    EXPECT_NEAR(channel_sum(out, "Rect____right"), 51411.4461, 1e-3);
    EXPECT_EQ(out.image.metadata.at("decryptomatte/channel/Rect____right"), "Rect_[]_right");
    EXPECT_EQ(out.image.metadata.at("decryptomatte/layer"), "uCryptoWildcard");
}

TEST(Frame, TypesThatCannotBeDecodedAreReportedAndKeptAsChannels) {
    // CryptoObject decodes; CryptoMaterial names a hash no one defines, so its ranks cannot be
    // read. It must not vanish: a warning, its reason on request, its channels in the image.
    TempDir dir;
    SyntheticExr spec;
    spec.pixel = [](int, int) { return RankList{{kA, 1.0f}}; };
    spec.with_metadata(manifest_of({"a"}));
    add_undecodable_type(spec);
    write_exr(dir / "two.exr", spec);
    const CryptomatteFile file = CryptomatteFile::open(dir / "two.exr");
    const Frame frame = load_frame(file);

    const std::string reason = "unsupported hash 'md5' (only 'MurmurHash3_32' is defined)";
    ASSERT_EQ(frame.cryptomattes.size(), 1u);
    ASSERT_EQ(frame.unloaded.size(), 1u);
    EXPECT_EQ(frame.unloaded[0].name, "CryptoMaterial");
    EXPECT_EQ(frame.unloaded[0].reason, reason);
    ASSERT_EQ(frame.warnings.size(), 1u);
    EXPECT_EQ(frame.warnings[0].text(), (dir / "two.exr").string() + ": CryptoMaterial: not loaded: " + reason);
    EXPECT_EQ(frame.warnings[0].code, "type-not-loaded");
    // Its channels are image channels now, with their values; CryptoObject's ranks are not.
    for (const char* c : {"CryptoMaterial00.R", "CryptoMaterial00.G", "CryptoMaterial00.B", "CryptoMaterial00.A"}) {
        ASSERT_TRUE(frame.image.find_channel(c)) << c;
        EXPECT_DOUBLE_EQ(channel_sum(frame, c), 0.25 * 8 * 6) << c;
    }
    EXPECT_FALSE(frame.image.find_channel("CryptoObject00.R"));

    EXPECT_EQ(frame.cryptomatte("CryptoObject").name, "CryptoObject");
    // The frame's errors name the file it was read from.
    const std::string two = (dir / "two.exr").string();
    EXPECT_EQ(frame.source, dir / "two.exr");
    EXPECT_EQ(error_text([&] { frame.cryptomatte("CryptoMaterial"); }), two + ": CryptoMaterial: " + reason);
    EXPECT_EQ(error_text([&] { frame.cryptomatte(""); }),
              two + ": the image holds 2 Cryptomatte types; choose one of: CryptoObject, CryptoMaterial (not loaded)");
    EXPECT_EQ(error_text([&] { frame.cryptomatte("Nope"); }),
              two + ": Nope: no such Cryptomatte type; available: CryptoObject, CryptoMaterial (not loaded)");
    // Asked for by name, it is an error, as with CryptomatteFile::type.
    FrameLoadOptions only;
    only.types = {"CryptoMaterial"};
    EXPECT_EQ(error_text([&] { load_frame(file, only); }),
              (dir / "two.exr").string() + ": CryptoMaterial: " + reason);

    // Encryptomatte will not put a fresh type in its place.
    Frame matte;
    matte.image = FloatImage(Box{0, 0, 7, 5}, Box{0, 0, 7, 5}, {"A"});
    Encryptomatte e;
    e.parameters().set("name", std::string("hero"));
    e.parameters().set("layer", std::string("CryptoMaterial"));
    const Frame* inputs[] = {&frame, &matte};
    EXPECT_EQ(error_text([&] { e.evaluate(inputs); }),
              two + ": CryptoMaterial: Encryptomatte: cannot extend this type: " + reason);
    // What is wrong with the matte names the matte's file.
    e.parameters().set("layer", std::string("CryptoObject"));
    e.parameters().set("matte_channel", std::string("M"));
    matte.source = dir / "hero.png";
    EXPECT_EQ(error_text([&] { e.evaluate(inputs); }),
              (dir / "hero.png").string() + ": CryptoObject: Encryptomatte: the matte input has no channel 'M'");
}

TEST(Encryptomatte, NewTypeRoundTrip) {
    // A soft matte: 0 at the left, 1 at the right.
    const Box window{0, 0, 9, 3};
    Frame matte;
    matte.image = FloatImage(window, window, {"A"});
    for (int y = 0; y <= 3; ++y)
        for (int x = 0; x <= 9; ++x) matte.image.pixels[matte.image.index(x, y)] = x / 9.0f;
    Encryptomatte e;
    e.parameters().set("name", std::string("hero"));
    const Frame empty;
    const Frame* inputs[] = {&empty, &matte};
    const Frame out = e.evaluate(inputs);
    const LoadedType& type = out.cryptomatte("CryptoObject");
    EXPECT_EQ(type.manifest->find("hero"), id_from_name("hero"));
    EXPECT_EQ(type.ranks->rank_count(), 6u);
    // Over a fresh type: hero m, background 1 - m, sorted by coverage.
    EXPECT_EQ(type.ranks->id_at(9, 0, 0), id_from_name("hero"));
    EXPECT_EQ(type.ranks->id_at(0, 0, 0), kBackgroundId);
    EXPECT_FLOAT_EQ(type.ranks->coverage_at(0, 0, 0), 1.0f);
    EXPECT_FLOAT_EQ(type.ranks->coverage_at(3, 0, 1), 3 / 9.0f);

    Keyer keyer;
    keyer.parameters().set("matte_list", std::string("hero"));
    const Frame keyed = keyer.evaluate(out);
    for (int x = 0; x <= 9; ++x) EXPECT_FLOAT_EQ(keyed.image.at(x, 2, *keyed.image.find_channel("A")), x / 9.0f);
}

TEST(Encryptomatte, OverAndUnderAnExistingType) {
    TempDir dir;
    const Frame frame = standard_frame(dir);
    Frame matte;
    const Box window = frame.display_window();
    matte.image = FloatImage(window, window, {"M"});
    std::fill(matte.image.pixels.begin(), matte.image.pixels.end(), 0.4f);
    Encryptomatte e;
    e.parameters().from_json(R"({"layer": "CryptoObject", "name": "d", "matte_channel": "M"})");
    const Frame* inputs[] = {&frame, &matte};
    const Id kD = id_from_name("d");
    {
        // The frame must outlive the reference (a temporary's type dangled: ASan).
        const Frame over_frame = e.evaluate(inputs);
        const LoadedType& over = over_frame.cryptomatte("CryptoObject");
        // (1,1): a 0.75, b 0.25 -> a 0.45, d 0.4, b 0.15.
        EXPECT_EQ(over.ranks->id_at(1, 1, 0), kA);
        EXPECT_FLOAT_EQ(over.ranks->coverage_at(1, 1, 0), 0.75f * 0.6f);
        EXPECT_EQ(over.ranks->id_at(1, 1, 1), kD);
        EXPECT_FLOAT_EQ(over.ranks->coverage_at(1, 1, 1), 0.4f);
        EXPECT_FLOAT_EQ(over.ranks->coverage_at(1, 1, 2), 0.25f * 0.6f);
        EXPECT_EQ(over.manifest->size(), 4u);
    }
    e.parameters().set("merge", std::string("under"));
    {
        const Frame under_frame = e.evaluate(inputs);
        const LoadedType& under = under_frame.cryptomatte("CryptoObject");
        // (1,1) is fully covered: d gets nothing and the pixel is unchanged.
        EXPECT_EQ(under.ranks->id_at(1, 1, 0), kA);
        EXPECT_FLOAT_EQ(under.ranks->coverage_at(1, 1, 0), 0.75f);
        EXPECT_FLOAT_EQ(under.ranks->coverage_at(1, 1, 2), 0.0f);
        // Bottom row: c 0.5, background 0.5 -> c 0.5, d 0.2, background 0.3.
        EXPECT_EQ(under.ranks->id_at(1, 5, 1), kBackgroundId);
        EXPECT_FLOAT_EQ(under.ranks->coverage_at(1, 5, 1), 0.3f);
        EXPECT_EQ(under.ranks->id_at(1, 5, 2), kD);
        EXPECT_FLOAT_EQ(under.ranks->coverage_at(1, 5, 2), 0.2f);
    }
    // Cutting to 2 ranks drops the smallest.
    e.parameters().set("merge", std::string("over"));
    e.parameters().set("ranks", 2);
    const Frame cut_frame = e.evaluate(inputs);
    const LoadedType& cut = cut_frame.cryptomatte("CryptoObject");
    EXPECT_EQ(cut.ranks->rank_count(), 2u);
    EXPECT_EQ(cut.ranks->id_at(1, 1, 1), kD);
}
