#include <cryptomatte/error.h>
#include <cryptomatte/matte_list.h>

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

using namespace cryptomatte;
using Kind = MatteEntry::Kind;

namespace {

// The uCryptoWildcard names of cornellBox_CryptoWildcard.0001.exr, in manifest order.
Manifest cornell_box() {
    Manifest m;
    for (const char* name : {"rect_[_top", "has_*_asterisk", "rect_][_bot", "Rect_[]_right",
                             "sphere_?_2", "has_n_asterisk", "Rect_]_left"})
        m.add(name, id_from_name(name));
    return m;
}

IdSet ids_of(std::initializer_list<const char*> names) {
    IdSet out;
    for (const char* name : names) out.insert(id_from_name(name));
    return out;
}

std::string parse_error(std::string_view text) {
    try {
        MatteList::parse(text);
    } catch (const Error& e) {
        EXPECT_EQ(e.reason(), e.what());  // no file or layer to prefix
        return e.reason();
    }
    return "no error";
}

std::string expand(std::string_view text) {
    const Manifest m = cornell_box();
    return MatteList::parse(text).expanded(m).format();
}

constexpr const char* kInteropList =
    R"(str, "str with space", "single 'quotes'", "with_a,_comma", "with comma, and \"quotes\"", )"
    R"(<123.45>, " space_in_front", "space_at_end ", "has_escape\\chars", "cyrillic равнина")";

constexpr Id k123_45 = 0x42f6e666;  // the bits of 123.45f
constexpr Id k1_2e_5 = 0x3749539c;  // the bits of 1.2e-5f

}  // namespace

TEST(MatteList, InteropTenEntries) {
    const MatteList list = MatteList::parse(kInteropList);
    const std::vector<MatteEntry> expected = {
        MatteEntry::name("str"),
        MatteEntry::name("str with space"),
        MatteEntry::name("single 'quotes'"),
        MatteEntry::name("with_a,_comma"),
        MatteEntry::name(R"(with comma, and "quotes")"),
        MatteEntry{Kind::Id, false, "123.45", k123_45},
        MatteEntry::name(" space_in_front"),
        MatteEntry::name("space_at_end "),
        MatteEntry::name(R"(has_escape\chars)"),
        MatteEntry::name("cyrillic равнина"),
    };
    EXPECT_EQ(list.entries(), expected);
    EXPECT_EQ(list.format(), kInteropList);
    EXPECT_EQ(MatteList(expected).format(), kInteropList);
    EXPECT_EQ(MatteList::parse(MatteList(expected).format()).entries(), expected);
}

TEST(MatteList, InteropListResolvesWithoutManifest) {
    const IdSet ids = MatteList::parse(kInteropList).resolve(nullptr);
    IdSet expected = ids_of({"str", "str with space", "single 'quotes'", "with_a,_comma",
                             R"(with comma, and "quotes")", " space_in_front", "space_at_end ",
                             R"(has_escape\chars)", "cyrillic равнина"});
    expected.insert(k123_45);
    EXPECT_EQ(ids.size(), 10u);
    EXPECT_EQ(ids, expected);
}

TEST(MatteList, GizmoExpansionPairs) {
    EXPECT_EQ(expand(R"("has_\*_asterisk", sphere_*)"), R"("has_\*_asterisk", "sphere_\?_2")");
    EXPECT_EQ(expand("*Rect*"), R"("Rect_\[\]_right", "Rect_\]_left")");
    EXPECT_EQ(expand("*rect*"), R"("rect_\[_top", "rect_\]\[_bot")");
}

TEST(MatteList, GizmoMatchTable) {
    const Manifest m = cornell_box();
    EXPECT_EQ(MatteList::parse("*Rect*").resolve(&m), ids_of({"Rect_[]_right", "Rect_]_left"}));
    EXPECT_EQ(MatteList::parse("*rect*").resolve(&m), ids_of({"rect_[_top", "rect_][_bot"}));
    EXPECT_EQ(MatteList::parse(R"(has_\*_asterisk)").resolve(&m), ids_of({"has_*_asterisk"}));
    EXPECT_EQ(MatteList::parse("sphere_*").resolve(&m), ids_of({"sphere_?_2"}));

    EXPECT_TRUE(wildcard_match(R"(has_\*_asterisk)", "has_*_asterisk"));
    EXPECT_FALSE(wildcard_match(R"(has_\*_asterisk)", "has_n_asterisk"));
    EXPECT_TRUE(wildcard_match("has_*_asterisk", "has_n_asterisk"));
    EXPECT_TRUE(wildcard_match("sphere_*", "sphere_?_2"));
    EXPECT_FALSE(wildcard_match("flower?", "flower25"));
    EXPECT_TRUE(wildcard_match("flower?", "flower2"));
}

TEST(MatteList, PickedNamesFormatAsTheGizmoWrites) {
    EXPECT_EQ(MatteEntry::name("has_*_asterisk").format(), R"("has_\*_asterisk")");
    EXPECT_EQ(MatteEntry::name("sphere_?_2").format(), R"("sphere_\?_2")");
}

TEST(MatteList, ExpandedKeepsNamesAndIdsAndDedups) {
    const Manifest m = cornell_box();
    const MatteList list = MatteList::parse(R"(sphere_?_2, <1.5>, sphere_*, -Rect_*, *_2)");
    EXPECT_EQ(list.expanded(m).entries(),
              (std::vector<MatteEntry>{
                  MatteEntry::name("sphere_?_2"),
                  MatteEntry{Kind::Id, false, "1.5", 0x3fc00000},
                  MatteEntry::name("Rect_[]_right", true),
                  MatteEntry::name("Rect_]_left", true),
              }));
    EXPECT_TRUE(MatteList::parse("nothing*").expanded(m).empty());
}

TEST(MatteList, WildcardBasics) {
    EXPECT_TRUE(wildcard_match("", ""));
    EXPECT_FALSE(wildcard_match("", "a"));
    EXPECT_TRUE(wildcard_match("*", ""));
    EXPECT_TRUE(wildcard_match("**", "abc"));
    EXPECT_FALSE(wildcard_match("?", ""));
    EXPECT_TRUE(wildcard_match("a*c", "abbbc"));
    EXPECT_TRUE(wildcard_match("a*c", "ac"));
    EXPECT_FALSE(wildcard_match("a*c", "abcd"));
    EXPECT_TRUE(wildcard_match("*c*c", "xcycc"));
    EXPECT_FALSE(wildcard_match("Sphere*", "sphere_1"));  // case-sensitive
}

TEST(MatteList, WildcardSets) {
    EXPECT_TRUE(wildcard_match("[!a]", "b"));
    EXPECT_FALSE(wildcard_match("[!a]", "a"));
    EXPECT_FALSE(wildcard_match("[!a]", ""));
    EXPECT_TRUE(wildcard_match("[^a]x", "bx"));
    EXPECT_FALSE(wildcard_match("[^a]x", "ax"));
    EXPECT_TRUE(wildcard_match("obj[0-9]", "obj7"));
    EXPECT_FALSE(wildcard_match("obj[0-9]", "objA"));
    EXPECT_TRUE(wildcard_match("[a-cx]", "x"));
    EXPECT_TRUE(wildcard_match("[a-cx]", "b"));
    EXPECT_FALSE(wildcard_match("[a-cx]", "d"));
    EXPECT_TRUE(wildcard_match("[a-]", "-"));
    EXPECT_TRUE(wildcard_match("[]a]", "]"));
    EXPECT_TRUE(wildcard_match("[!]a]", "b"));
    EXPECT_FALSE(wildcard_match("[!]a]", "]"));
    EXPECT_TRUE(wildcard_match(R"([\]])", "]"));
    EXPECT_TRUE(wildcard_match(R"([\!a])", "!"));
    EXPECT_TRUE(wildcard_match(R"(Rect_[\[]*)", "Rect_[]_right"));
    EXPECT_FALSE(wildcard_match(R"(Rect_[\[]*)", "Rect_]_left"));
    // An unclosed '[' is a literal '['.
    EXPECT_TRUE(wildcard_match("rect_[_top", "rect_[_top"));
    EXPECT_FALSE(wildcard_match("rect_[_top", "rect_x_top"));
    EXPECT_TRUE(wildcard_match("a[b*", "a[bcd"));
}

TEST(MatteList, WildcardUtf8) {
    EXPECT_TRUE(wildcard_match("р?внина", "равнина"));
    EXPECT_TRUE(wildcard_match("???????", "равнина"));  // 7 characters, 14 bytes
    EXPECT_FALSE(wildcard_match("??????", "равнина"));
    EXPECT_FALSE(wildcard_match("??????????????", "равнина"));
    EXPECT_TRUE(wildcard_match("*?на", "равнина"));
    EXPECT_TRUE(wildcard_match("[а-я]авнина", "равнина"));
    EXPECT_TRUE(wildcard_match("[!р]авнина", "хавнина"));
    EXPECT_FALSE(wildcard_match("[!р]авнина", "равнина"));
    EXPECT_TRUE(wildcard_match("m?dchen", "mädchen"));
    EXPECT_TRUE(wildcard_match("m[äö]dchen", "mädchen"));
}

TEST(MatteList, WildcardEscapes) {
    EXPECT_TRUE(wildcard_match(R"(a\?b)", "a?b"));
    EXPECT_FALSE(wildcard_match(R"(a\?b)", "axb"));
    EXPECT_TRUE(wildcard_match(R"(\[x\])", "[x]"));
    EXPECT_TRUE(wildcard_match(R"(a\\b)", R"(a\b)"));
    EXPECT_TRUE(wildcard_match(R"(\q)", "q"));
    EXPECT_TRUE(wildcard_match(R"(a\)", R"(a\)"));  // a trailing '\' is itself
}

TEST(MatteList, WildcardHasNoExponentialBlowup) {
    const std::string name(100000, 'a');
    const auto start = std::chrono::steady_clock::now();
    EXPECT_FALSE(wildcard_match("*a*a*a*a*a*a*a*a*b", name));
    EXPECT_TRUE(wildcard_match("*a*a*a*a*a*a*a*a*a", name));
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST(MatteList, EscapeWildcards) {
    EXPECT_EQ(escape_wildcards(R"(a*b?c[d]e\f"g)"), R"(a\*b\?c\[d\]e\\f"g)");
    for (const char* name : {"has_*_asterisk", "rect_][_bot", R"(x\[y)", "равнина"})
        EXPECT_TRUE(wildcard_match(escape_wildcards(name), name)) << name;
    EXPECT_FALSE(wildcard_match(escape_wildcards("a*"), "ab"));
}

TEST(MatteList, BlankListIsEmpty) {
    EXPECT_TRUE(MatteList::parse("").empty());
    EXPECT_TRUE(MatteList::parse("   ").empty());
    EXPECT_EQ(MatteList().format(), "");
    EXPECT_TRUE(MatteList().resolve(nullptr).empty());
}

TEST(MatteList, Spaces) {
    EXPECT_EQ(MatteList::parse("  a ,   b c  ,c").entries(),
              (std::vector<MatteEntry>{MatteEntry::name("a"), MatteEntry::name("b c"),
                                       MatteEntry::name("c")}));
    EXPECT_EQ(MatteList::parse(R"("  a  " , b)").entries()[0], MatteEntry::name("  a  "));
    // A backslash does not escape a space (the gizmo reads it as itself): quote to keep one.
    EXPECT_EQ(MatteList::parse(R"(a\ \ )").entries()[0], MatteEntry::name(R"(a\ \)"));
}

TEST(MatteList, Escapes) {
    const auto first = [](std::string_view text) { return MatteList::parse(text).entries()[0]; };
    EXPECT_EQ(first(R"(\"q\")"), MatteEntry::name(R"("q")"));
    EXPECT_EQ(first(R"("a\\b")"), MatteEntry::name(R"(a\b)"));
    // Before any other character, and at the end, a backslash is itself, as in the gizmo.
    EXPECT_EQ(first(R"(a\xb)"), MatteEntry::name(R"(a\xb)"));
    EXPECT_EQ(first(R"(\<1.5>)"), MatteEntry::name(R"(\<1.5>)"));
    EXPECT_EQ(first(R"(abc\)"), MatteEntry::name(R"(abc\)"));
    EXPECT_EQ(MatteList::parse(R"(a\,b)").entries(),
              (std::vector<MatteEntry>{MatteEntry::name(R"(a\)"), MatteEntry::name("b")}));
    EXPECT_EQ(first(R"("<1.5>")"), MatteEntry::name("<1.5>"));
    EXPECT_EQ(first(R"(rect_\]\[_bot)"), MatteEntry::name("rect_][_bot"));
    // An unescaped quote inside an unquoted entry is literal, as Python's csv reads it.
    EXPECT_EQ(first(R"(a"b)"), MatteEntry::name(R"(a"b)"));
}

TEST(MatteList, PatternsKeepCanonicalEscapes) {
    const auto first = [](std::string_view text) { return MatteList::parse(text).entries()[0]; };
    EXPECT_EQ(first("sphere_*"), MatteEntry::pattern("sphere_*"));
    EXPECT_EQ(first("sphere_*").kind, Kind::Pattern);
    EXPECT_EQ(first(R"("has_\*_*")"), (MatteEntry{Kind::Pattern, false, R"(has_\*_*)", 0}));
    EXPECT_EQ(first(R"(a\xb\\c*)"), (MatteEntry{Kind::Pattern, false, R"(a\\xb\\c*)", 0}));
    EXPECT_EQ(first(R"("a \"b\" *")"), (MatteEntry{Kind::Pattern, false, R"(a "b" *)", 0}));
    EXPECT_EQ(first("obj[12]"), (MatteEntry{Kind::Pattern, false, "obj[12]", 0}));
    EXPECT_EQ(first("x?"), (MatteEntry{Kind::Pattern, false, "x?", 0}));
    EXPECT_EQ(MatteEntry::pattern(R"(\x\*y*\)").text, R"(x\*y*\\)");

    EXPECT_EQ(MatteEntry::pattern(R"(a "b" *)").format(), R"("a \"b\" *")");
    EXPECT_EQ(MatteEntry::pattern(R"(has_\*_*)").format(), R"("has_\*_*")");
    EXPECT_EQ(MatteEntry::pattern("-x*").format(), R"("-x*")");
}

TEST(MatteList, Exclusions) {
    const auto first = [](std::string_view text) { return MatteList::parse(text).entries()[0]; };
    EXPECT_EQ(first("-sphere"), MatteEntry::name("sphere", true));
    EXPECT_EQ(first(R"(-"quoted name")"), MatteEntry::name("quoted name", true));
    EXPECT_EQ(first(R"("-name")"), MatteEntry::name("-name"));
    EXPECT_EQ(first(R"(\-name)"), MatteEntry::name(R"(\-name)"));  // no escape: the gizmo's reading
    EXPECT_EQ(first("--name"), MatteEntry::name("-name", true));
    EXPECT_EQ(first("-sphere_*"), MatteEntry::pattern("sphere_*", true));
    EXPECT_EQ(first("-<1.5>"), (MatteEntry{Kind::Id, true, "1.5", 0x3fc00000}));

    EXPECT_EQ(MatteEntry::name("-name").format(), R"("-name")");
    EXPECT_EQ(MatteEntry::name("-name", true).format(), R"(-"-name")");
    EXPECT_EQ(MatteEntry::name("quoted name", true).format(), R"(-"quoted name")");
    EXPECT_EQ(MatteEntry::pattern("sphere_*", true).format(), "-sphere_*");
    EXPECT_EQ(MatteEntry::raw_id(0x3fc00000, true).format(), "-<1.5>");
}

TEST(MatteList, ResolveInclusionsMinusExclusions) {
    const Manifest m = cornell_box();
    EXPECT_EQ(MatteList::parse("*_asterisk, -has_n_asterisk").resolve(&m),
              ids_of({"has_*_asterisk"}));
    EXPECT_EQ(MatteList::parse("*ect*, -Rect*, sphere_?_2").resolve(&m),
              ids_of({"rect_[_top", "rect_][_bot", "sphere_?_2"}));
    // Only exclusions: everything in the manifest but those.
    EXPECT_EQ(MatteList::parse("-*ect*, -has_n_asterisk").resolve(&m),
              ids_of({"has_*_asterisk", "sphere_?_2"}));
    // Even when the exclusions match nothing: everything (a warning says so).
    EXPECT_EQ(MatteList::parse("-[x-z]*").resolve(&m).size(), m.size());
    // Without a manifest, patterns match nothing and there is no "everything" to start from.
    EXPECT_TRUE(MatteList::parse("*").resolve(nullptr).empty());
    EXPECT_TRUE(MatteList::parse("-torus").resolve(nullptr).empty());
    EXPECT_EQ(MatteList::parse("torus, cube, -cube").resolve(nullptr), ids_of({"torus"}));
}

TEST(MatteList, UnknownNamesAreHashed) {
    const Manifest m = cornell_box();
    const IdSet torus = {0xf19c73fdu};  // raw hash, already a valid float
    EXPECT_EQ(MatteList::parse("torus").resolve(nullptr), torus);
    EXPECT_EQ(MatteList::parse("torus").resolve(&m), torus);
    EXPECT_EQ(MatteList::parse("равнина").resolve(nullptr), IdSet{0x9623511eu});
    // raw 00734d5c has exponent 0, so the ID gets bit 23 flipped.
    EXPECT_EQ(MatteList::parse("obj45").resolve(nullptr), IdSet{0x00f34d5cu});
    EXPECT_EQ(MatteList::parse(R"(has_\*_asterisk, -has_\*_asterisk)").resolve(nullptr),
              IdSet{});

    // A name the manifest knows takes the manifest's ID.
    Manifest custom;
    custom.add("torus", 0x12345678);
    EXPECT_EQ(MatteList::parse("torus").resolve(&custom), IdSet{0x12345678u});
}

TEST(MatteList, FloatIds) {
    const MatteList list = MatteList::parse("<1.2e-5>");
    ASSERT_EQ(list.entries().size(), 1u);
    EXPECT_EQ(list.entries()[0], (MatteEntry{Kind::Id, false, "1.2e-5", k1_2e_5}));
    EXPECT_EQ(list.resolve(nullptr), IdSet{k1_2e_5});
    EXPECT_EQ(list.format(), "<1.2e-5>");
    EXPECT_EQ(MatteList::parse(" <+1.5> , <-2.5>  ").format(), "<+1.5>, <-2.5>");
    EXPECT_EQ(MatteList::parse("<-2.5>").resolve(nullptr), IdSet{0xc0200000u});

    const MatteEntry id = MatteEntry::raw_id(k123_45);
    EXPECT_EQ(id.kind, Kind::Id);
    EXPECT_EQ(id.text, "123.449996948");
    EXPECT_EQ(id.format(), format_float_id(k123_45));
    EXPECT_EQ(MatteList::parse(id.format()).entries()[0], id);
    EXPECT_EQ(MatteList(std::vector<MatteEntry>{id}).resolve(nullptr), IdSet{k123_45});
}

TEST(MatteList, FormatQuotesOnlyWhenNeeded) {
    EXPECT_EQ(MatteEntry::name("bunny").format(), "bunny");
    EXPECT_EQ(MatteEntry::name("равнина").format(), "равнина");
    EXPECT_EQ(MatteEntry::name("a b").format(), R"("a b")");
    EXPECT_EQ(MatteEntry::name("a,b").format(), R"("a,b")");
    EXPECT_EQ(MatteEntry::name(R"(a"b)").format(), R"("a\"b")");
    EXPECT_EQ(MatteEntry::name(R"(a\b)").format(), R"("a\\b")");
    EXPECT_EQ(MatteEntry::name("<1.5>").format(), R"("<1.5>")");
    EXPECT_EQ(MatteEntry::name("a<b>").format(), "a<b>");
    EXPECT_EQ(MatteEntry::name("").format(), R"("")");
}

TEST(MatteList, FormatThenParseGivesTheEntriesBack) {
    const std::vector<MatteEntry> entries = {
        MatteEntry::name("plain"),
        MatteEntry::name(""),
        MatteEntry::name("-dash"),
        MatteEntry::name("<1.5>"),
        MatteEntry::name(R"(all "of" \ it, *?[] and more )"),
        MatteEntry::name("rect_][_bot", true),
        MatteEntry::pattern(R"(has_\*_*)"),
        MatteEntry::pattern(R"(a, "b" [!c-e]?)", true),
        MatteEntry::raw_id(k1_2e_5),
        MatteEntry::raw_id(0x80000000u, true),  // -0.0 stays distinct from 0
        MatteEntry{Kind::Id, false, "123.45", k123_45},
    };
    const std::string text = MatteList(entries).format();
    EXPECT_EQ(MatteList::parse(text).entries(), entries) << text;
    EXPECT_EQ(MatteList::parse(text).format(), text);
}

TEST(MatteList, AddAndRemove) {
    MatteList list = MatteList::parse("a, <123.45>");
    list.add(MatteEntry::name("a"));
    list.add(MatteEntry::name("b"));
    list.add(MatteEntry::name("b", true));     // an exclusion is a different entry
    list.add(MatteEntry::raw_id(k123_45));     // same bits as <123.45>
    list.add(MatteEntry::raw_id(0x3fc00000));  // 1.5
    EXPECT_EQ(list.format(), "a, <123.45>, b, -b, <1.5>");

    EXPECT_TRUE(list.remove(MatteEntry::name("b")));
    EXPECT_FALSE(list.remove(MatteEntry::name("b")));
    EXPECT_TRUE(list.remove(MatteEntry::raw_id(k123_45)));  // removes <123.45>
    EXPECT_FALSE(list.remove(MatteEntry::name("c")));
    EXPECT_EQ(list.format(), "a, -b, <1.5>");

    MatteList dups({MatteEntry::name("x"), MatteEntry::name("y"), MatteEntry::name("x")});
    EXPECT_TRUE(dups.remove(MatteEntry::name("x")));
    EXPECT_EQ(dups.format(), "y");
}

TEST(MatteList, ErrorUnterminatedQuote) {
    EXPECT_EQ(parse_error(R"(a, b, "x)"), "matte list: unterminated quote at column 7");
    EXPECT_EQ(parse_error(R"("abc\")"), "matte list: unterminated quote at column 1");
    EXPECT_EQ(parse_error(R"(-"abc)"), "matte list: unterminated quote at column 2");
    EXPECT_EQ(parse_error(R"("равнина)"), "matte list: unterminated quote at column 1");
    EXPECT_EQ(parse_error(R"(равнина, "x)"), "matte list: unterminated quote at column 17");
}

TEST(MatteList, ErrorEmptyEntry) {
    EXPECT_EQ(parse_error("a,,b"), "matte list: empty entry at column 3");
    EXPECT_EQ(parse_error("a, ,b"), "matte list: empty entry at column 4");
    EXPECT_EQ(parse_error(",a"), "matte list: empty entry at column 1");
    EXPECT_EQ(parse_error("a,"), "matte list: empty entry at column 3");
    EXPECT_EQ(parse_error("a,   "), "matte list: empty entry at column 6");
    EXPECT_EQ(parse_error("a, -, b"), "matte list: empty entry at column 4");
    EXPECT_EQ(parse_error("-"), "matte list: empty entry at column 1");
}

TEST(MatteList, ErrorInvalidId) {
    EXPECT_EQ(parse_error("<abc>"), "matte list: invalid ID <abc> at column 1");
    EXPECT_EQ(parse_error("x, <inf>"), "matte list: invalid ID <inf> at column 4");
    EXPECT_EQ(parse_error("<nan>"), "matte list: invalid ID <nan> at column 1");
    EXPECT_EQ(parse_error("<1e39>"), "matte list: invalid ID <1e39> at column 1");
    EXPECT_EQ(parse_error("-<>"), "matte list: invalid ID <> at column 2");
    EXPECT_EQ(parse_error("<1.5"), "matte list: invalid ID <1.5 at column 1");
    EXPECT_EQ(parse_error("<1.5>x, y"), "matte list: invalid ID <1.5>x at column 1");
    EXPECT_EQ(parse_error("< 1.5>"), "matte list: invalid ID < 1.5> at column 1");
}

TEST(MatteList, ErrorTextAfterClosingQuote) {
    EXPECT_EQ(parse_error(R"("a"b)"), "matte list: text after closing quote at column 4");
    EXPECT_EQ(parse_error(R"(x, "a"  b, c)"), "matte list: text after closing quote at column 9");
    EXPECT_EQ(parse_error(R"("a""b")"), "matte list: text after closing quote at column 4");
    EXPECT_EQ(MatteList::parse(R"("a"  , b)").format(), "a, b");
}

// The knob text the gizmo writes for a name (cryptomatte_utilities.py: the wildcard escapes,
// then the CSV quoting and escaping, as getValue() shows it), and back.
TEST(MatteList, GizmoKnobTextBothWays) {
    const std::vector<std::pair<std::string, std::string>> names = {
        {"bunny", "bunny"},
        {"has_*_asterisk", R"("has_\*_asterisk")"},
        {R"(\brack*[et])", R"("\\brack\*\[et\]")"},  // StringEncoder's own example
        {R"(name\withslashes)", R"("name\\withslashes")"},
        {R"(with comma, and "quotes")", R"("with comma, and \"quotes\"")"},
        {"rect_][_bot", R"("rect_\]\[_bot")"},
        {"sphere_?_2", R"("sphere_\?_2")"},
        {"cyrillic равнина", R"("cyrillic равнина")"},
    };
    for (const auto& [name, knob] : names) {
        SCOPED_TRACE(name);
        EXPECT_EQ(MatteEntry::name(name).format(), knob);
        EXPECT_EQ(MatteList::parse(knob).entries(), std::vector<MatteEntry>{MatteEntry::name(name)});
    }
    // The gizmo reads a backslash before an ordinary character as a backslash.
    EXPECT_EQ(MatteList::parse(R"("name\withslashes", other)").entries(),
              (std::vector<MatteEntry>{MatteEntry::name(R"(name\withslashes)"), MatteEntry::name("other")}));
}

TEST(MatteList, GizmoListsSelectTheSameSetsBothWays) {
    // The gizmo's CSV test list, and a list of every escaped name above: parsed, resolved
    // against a manifest holding the names; written again and resolved again.
    Manifest m;
    const std::vector<std::string> raw = {
        "str", "str with space", "single 'quotes'", "with_a,_comma", R"(with comma, and "quotes")",
        " space_in_front", "space_at_end ", R"(has_escape\chars)", "cyrillic равнина",
        "has_*_asterisk", "has_n_asterisk", R"(\brack*[et])", R"(name\withslashes)", "rect_][_bot"};
    for (const std::string& n : raw) m.add(n, id_from_name(n));
    const std::string escaped =
        R"("has_\*_asterisk", "\\brack\*\[et\]", "name\withslashes", "rect_\]\[_bot")";
    for (const std::string list : {std::string(kInteropList), escaped}) {
        SCOPED_TRACE(list);
        const MatteList parsed = MatteList::parse(list);
        IdSet expected;
        for (const MatteEntry& e : parsed.entries()) {
            ASSERT_NE(e.kind, Kind::Pattern) << e.text;  // every wildcard in them is escaped
            expected.insert(e.kind == Kind::Id ? e.id : *m.find(e.text));
        }
        EXPECT_EQ(parsed.resolve(&m), expected);
        EXPECT_EQ(MatteList::parse(parsed.format()).resolve(&m), expected);
    }
    EXPECT_EQ(MatteList::parse(escaped).resolve(&m),
              (IdSet{id_from_name("has_*_asterisk"), id_from_name(R"(\brack*[et])"),
                     id_from_name(R"(name\withslashes)"), id_from_name("rect_][_bot")}));
}

TEST(MatteListResolve, ANameNotInTheManifestSuggestsTheNearOnes) {
    Manifest m;
    for (const char* name : {"/cube1", "chair01:seat", "Hero", "sphere_big", "/set/room/lamp"})
        m.add(name, id_from_name(name));
    const auto warning = [&](std::string_view text) {
        Warnings warnings;
        MatteList::parse(text).resolve(&m, &warnings);
        return warnings.size() == 1 ? warnings.front().message : std::string("(no single warning)");
    };
    const auto hash = [](const char* name) { return format_float_id(id_from_name(name)); };
    // The leading '/' left out, a namespace left out, the case, a typo.
    EXPECT_EQ(warning("cube1"), "cube1 is not in the manifest; selecting its hash " + hash("cube1") +
                                    "; did you mean /cube1?");
    EXPECT_EQ(warning("seat"), "seat is not in the manifest; selecting its hash " + hash("seat") +
                                   "; did you mean chair01:seat?");
    EXPECT_EQ(warning("hero"), "hero is not in the manifest; selecting its hash " + hash("hero") +
                                   "; did you mean Hero?");
    EXPECT_EQ(warning("sphere_bgi"), "sphere_bgi is not in the manifest; selecting its hash " + hash("sphere_bgi") +
                                         "; did you mean sphere_big?");
    EXPECT_EQ(warning("lamp"), "lamp is not in the manifest; selecting its hash " + hash("lamp") +
                                   "; did you mean /set/room/lamp?");
    // Nothing near: no suggestion.
    EXPECT_EQ(warning("teapot"), "teapot is not in the manifest; selecting its hash " + hash("teapot"));
}

// ---- Nuke's paste text for a Cryptomatte gizmo (nuke_node.h).

namespace {

// Reads one double-quoted Tcl word back as Tcl does (backslash escapes), for round trips.
std::string tcl_unquote(const std::string& word) {
    std::string out;
    for (std::size_t i = 1; i + 1 < word.size(); ++i) {
        if (word[i] != '\\') {
            out += word[i];
            continue;
        }
        const char next = word[++i];
        out += next == 'n' ? '\n' : next == 't' ? '\t' : next;
    }
    return out;
}

}  // namespace

TEST(NukeNode, IsTheGizmoWithItsLayerLockedAndTheMatteList) {
    const std::string list = MatteList::parse(R"(has_\*_asterisk, "sphere_\?_2")").format();
    EXPECT_EQ(nuke_cryptomatte_node("uCryptoWildcard", list),
              "set cut_paste_input [stack 0]\n"
              "push $cut_paste_input\n"
              "Cryptomatte {\n"
              " cryptoLayer \"uCryptoWildcard\"\n"
              " cryptoLayerLock true\n"
              R"( matteList "\"has_\\*_asterisk\", \"sphere_\\?_2\"")" "\n"
              " selected true\n"
              "}\n");
}

TEST(NukeNode, QuotingSurvivesTclForHostileNames) {
    for (const std::string text : {std::string(R"(a "b" \c [exec rm] $env {x})"), std::string("tab\tnew\nline"),
                                   std::string("/obj/instance1:instances:12"), std::string("caf\xc3\xa9/\xe4\xb8\xad")}) {
        const std::string quoted = nuke_quoted(text);
        EXPECT_EQ(tcl_unquote(quoted), text);
        // No unescaped substitution survives: every [ and $ is preceded by a backslash.
        for (std::size_t i = 1; i < quoted.size(); ++i)
            if (quoted[i] == '[' || quoted[i] == '$') EXPECT_EQ(quoted[i - 1], '\\') << quoted;
    }
    EXPECT_EQ(nuke_quoted(""), "\"\"");
}
