// The corrupt-file corpus (docs/robustness.md): writes broken Cryptomatte files, made from
// valid ones, into a folder, with an index `cases.tsv` that says what each case is and what
// the cryptomatte command must do with it. tests/test_corrupt_corpus.cpp runs the command
// over every case; scripts/corrupt-corpus DIR writes the corpus for a person to try.
//
//   corrupt_corpus DIR [GROUP...]
//
// Groups: truncated bitflips structure windows metadata utf8 huge sidecars (default: all).
// cases.tsv has one line per case, tab separated:
//   group  name  file  codes  checked_in  message  description
// - file: relative to DIR.
// - codes: the exit codes of info, extract, pick and lint, in that order, one character
//   each; '*' is any code the command documents (0 or 1; 0, 1 or 3 for lint); 's' marks a
//   case that is skipped, with the reason in `message`.
// - checked_in: which of those commands (i, e, p, l) must print `message` (stdout or
//   stderr); '-' for none.
#include "support/synthetic_exr.h"

#include <cryptomatte/id.h>

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using namespace cryptomatte;
using namespace cryptomatte::test;

namespace {

const Id kA = id_from_name("a");
const Id kB = id_from_name("b");
const Id kC = id_from_name("c");

std::string hex_entry(const std::string& name) {
    return fmt::format("\"{}\":\"{}\"", name, id_to_hex(id_from_name(name)));
}

const std::string kManifest = "{" + hex_entry("a") + "," + hex_entry("b") + "," + hex_entry("c") + "}";

// 16x12, six ranks: a over b on the left, b on the right, c and background on the bottom.
SyntheticExr valid_spec() {
    SyntheticExr spec;
    spec.display = {0, 0, 15, 11};
    spec.data = {0, 0, 15, 11};
    spec.pixel = [](int x, int y) -> RankList {
        if (y >= 10) return {{kC, 0.5f}, {kBackgroundId, 0.5f}};
        if (x < 8) return {{kA, 0.75f}, {kB, 0.25f}};
        return {{kB, 1.0f}};
    };
    spec.with_metadata(kManifest);
    return spec;
}

std::string read_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& path, std::string_view bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

// The end of a single-part header: after the magic, the version and every attribute.
std::size_t header_end(const std::string& exr) {
    std::size_t at = 8;
    while (at < exr.size() && exr[at] != '\0') {
        at = exr.find('\0', at) + 1;  // name
        at = exr.find('\0', at) + 1;  // type
        std::int32_t size = 0;
        std::memcpy(&size, exr.data() + at, 4);
        at += 4 + static_cast<std::size_t>(size);
    }
    return at + 1;
}

// Hand-made EXR headers, for what OpenEXR refuses to write (absurd windows, lying sizes).
struct RawHeader {
    std::string bytes;

    template <typename T>
    static std::string raw(T value) {
        std::string s(sizeof value, '\0');
        std::memcpy(s.data(), &value, sizeof value);
        return s;
    }
    RawHeader& attribute(const std::string& name, const std::string& type, const std::string& value,
                         std::optional<std::int32_t> claimed_size = std::nullopt) {
        bytes += name + '\0' + type + '\0';
        bytes += raw(claimed_size.value_or(static_cast<std::int32_t>(value.size())));
        bytes += value;
        return *this;
    }
    RawHeader& box(const std::string& name, int xmin, int ymin, int xmax, int ymax) {
        return attribute(name, "box2i", raw(xmin) + raw(ymin) + raw(xmax) + raw(ymax));
    }
    // Float channels (pixel type 2), unsampled.
    RawHeader& channels(const std::vector<std::string>& names, std::int32_t pixel_type = 2) {
        std::string list;
        for (const std::string& n : names)
            list += n + '\0' + raw(pixel_type) + std::string(4, '\0') + raw(std::int32_t{1}) + raw(std::int32_t{1});
        return attribute("channels", "chlist", list + '\0');
    }
    RawHeader& string(const std::string& name, const std::string& value) {
        return attribute(name, "string", value);
    }
    // The required attributes of a Cryptomatte header with one type, CryptoObject.
    static RawHeader cryptomatte(int data_w, int data_h, int display_w, int display_h,
                                 char compression) {
        RawHeader h;
        std::vector<std::string> names;
        for (int layer = 0; layer < 3; ++layer)
            for (const char* c : {"A", "B", "G", "R"}) names.push_back(fmt::format("CryptoObject{:02d}.{}", layer, c));
        h.channels(names);
        h.attribute("compression", "compression", std::string(1, compression));
        h.box("dataWindow", 0, 0, data_w - 1, data_h - 1);
        h.box("displayWindow", 0, 0, display_w - 1, display_h - 1);
        h.attribute("lineOrder", "lineOrder", std::string(1, '\0'));
        h.attribute("pixelAspectRatio", "float", raw(1.0f));
        h.attribute("screenWindowCenter", "v2f", raw(0.0f) + raw(0.0f));
        h.attribute("screenWindowWidth", "float", raw(1.0f));
        h.string("cryptomatte/abc1234/name", "CryptoObject");
        h.string("cryptomatte/abc1234/hash", "MurmurHash3_32");
        h.string("cryptomatte/abc1234/conversion", "uint32_to_float32");
        h.string("cryptomatte/abc1234/manifest", kManifest);
        return h;
    }
    // Magic, version 2 with `flags`, the attributes, the end of the header, then `tail`
    // (a few bytes of what would be the offset table).
    std::string file(std::int32_t flags, const std::string& tail) const {
        return std::string("\x76\x2f\x31\x01", 4) + raw(std::int32_t{2} | flags) + bytes + '\0' + tail;
    }
};

constexpr std::int32_t kTiledFlag = 0x200;

class Corpus {
public:
    explicit Corpus(fs::path dir) : dir_(std::move(dir)), index_(dir_ / "cases.tsv") {}

    const fs::path& dir() const { return dir_; }

    // Records a case; `file` is relative to the corpus folder.
    void add(const std::string& group, const std::string& name, const fs::path& file,
             const std::string& codes, const std::string& checked_in, const std::string& message,
             const std::string& description) {
        index_ << group << '\t' << name << '\t' << file.string() << '\t' << codes << '\t' << checked_in
               << '\t' << message << '\t' << description << '\n';
        ++count_;
    }
    std::size_t count() const { return count_; }

    // A folder of its own for a case whose files sit together (sidecars).
    fs::path folder(const std::string& name) const {
        fs::create_directories(dir_ / name);
        return name;
    }

private:
    fs::path dir_;
    std::ofstream index_;
    std::size_t count_ = 0;
};

// The valid files every damaged case starts from, in valid/.
struct Bases {
    std::string scanline;  // ZIP, 16x12
    std::string tiled;     // PIZ, 4x4 tiles
    std::string uncompressed;
};

Bases write_bases(Corpus& c) {
    fs::create_directories(c.dir() / "valid");
    write_exr(c.dir() / "valid/scanline.exr", valid_spec());
    SyntheticExr tiled = valid_spec();
    tiled.tiled = true;
    tiled.compression = Imf::PIZ_COMPRESSION;
    write_exr(c.dir() / "valid/tiled.exr", tiled);
    SyntheticExr parts = valid_spec();
    parts.part_per_layer = true;
    parts.tiled = true;
    write_exr(c.dir() / "valid/multipart.exr", parts);
    SyntheticExr raw = valid_spec();
    raw.compression = Imf::NO_COMPRESSION;
    write_exr(c.dir() / "valid/uncompressed.exr", raw);
    c.add("valid", "scanline", "valid/scanline.exr", "0000", "-", "",
          "the valid scanline file (ZIP) the damaged cases are made from");
    c.add("valid", "tiled", "valid/tiled.exr", "0000", "-", "", "the valid tiled file (PIZ, 4x4 tiles)");
    c.add("valid", "multipart", "valid/multipart.exr", "0000", "-", "",
          "a valid tiled multi-part file, one rank layer per part");
    c.add("valid", "uncompressed", "valid/uncompressed.exr", "0000", "-", "", "the valid uncompressed file");
    return {read_bytes(c.dir() / "valid/scanline.exr"), read_bytes(c.dir() / "valid/tiled.exr"),
            read_bytes(c.dir() / "valid/uncompressed.exr")};
}

void truncated(Corpus& c, const Bases& bases) {
    fs::create_directories(c.dir() / "truncated");
    struct Base {
        std::string label;
        const std::string& bytes;
        std::size_t table;  // offset table bytes: 1 chunk of 16 rows; 4 x 3 tiles
    };
    for (const Base& base : {Base{"scanline", bases.scanline, 8}, Base{"tiled", bases.tiled, 96}}) {
        const std::string& bytes = base.bytes;
        const std::size_t header = header_end(bytes);
        const std::size_t pixels = header + base.table;
        std::set<std::size_t> offsets = {1, 3, 4, 7, 8, 9, 20, header - 1, header, header + 4,
                                         pixels - 1, pixels, pixels + 4, bytes.size() - 1};
        // Through the header, densely, and through the pixels.
        const std::size_t steps = base.label == "scanline" ? 16 : 8;
        for (std::size_t i = 1; i < steps; ++i) offsets.insert(header * i / steps);
        for (std::size_t i = 1; i < steps; ++i) offsets.insert(pixels + (bytes.size() - pixels) * i / steps);
        for (std::size_t at : offsets) {
            const std::string name = fmt::format("{}_{:06d}", base.label, at);
            const fs::path file = fs::path("truncated") / (name + ".exr");
            write_bytes(c.dir() / file, std::string_view(bytes).substr(0, at));
            const std::string description =
                fmt::format("{} file ({} bytes: header {}, offset table {}) cut at byte {}", base.label,
                            bytes.size(), header, base.table, at);
            if (at < 4)
                c.add("truncated", name, file, "1111", "iepl", "not an OpenEXR file", description);
            else if (at < header)
                c.add("truncated", name, file, "1111", "iepl", ": it is truncated", description);
            else if (at < pixels)
                c.add("truncated", name, file, "1111", "iepl", "the file is truncated or corrupt", description);
            else  // The header reads, so pick may find its row; info and lint see the missing
                  // chunks in the offset table, extract fails reading the rows.
                c.add("truncated", name, file, "11*1", "il", "is incomplete", description);
        }
    }
}

void bitflips(Corpus& c, const Bases& bases) {
    fs::create_directories(c.dir() / "bitflips");
    for (const auto& [label, bytes] : {std::pair<std::string, const std::string&>{"header", bases.scanline},
                                       {"pixels_zip", bases.scanline},
                                       {"pixels_raw", bases.uncompressed}}) {
        const std::size_t header = header_end(bytes);
        // The header after the magic number; the pixels after the offset table (one chunk
        // of 16 rows for ZIP, 12 chunks of a row uncompressed).
        const std::size_t from = label == "header" ? 4 : header + (label == "pixels_zip" ? 8 : 96);
        const std::size_t to = label == "header" ? header : bytes.size();
        const unsigned seeds = label == "header" ? 20 : 10;
        for (unsigned seed = 1; seed <= seeds; ++seed) {
            std::mt19937 random(seed * 7919u + static_cast<unsigned>(label.size()));
            std::string flipped = bytes;
            const int flips = 1 + static_cast<int>(seed % 3);
            std::string where;
            for (int f = 0; f < flips; ++f) {
                const std::size_t at = from + random() % (to - from);
                const int bit = static_cast<int>(random() % 8);
                flipped[at] = static_cast<char>(flipped[at] ^ (1 << bit));
                where += fmt::format("{}{}:{}", where.empty() ? "" : ", ", at, bit);
            }
            const std::string name = fmt::format("{}_seed{:02d}", label, seed);
            const fs::path file = fs::path("bitflips") / (name + ".exr");
            write_bytes(c.dir() / file, flipped);
            c.add("bitflips", name, file, "****", "-", "",
                  fmt::format("{} bit flips (byte:bit) at {}", label, where));
        }
    }
}

void structure(Corpus& c) {
    const fs::path d = c.folder("structure");
    write_bytes(c.dir() / d / "empty.exr", "");
    c.add("structure", "empty", d / "empty.exr", "1111", "iepl", "not an OpenEXR file", "an empty file");
    write_bytes(c.dir() / d / "text.exr", "this is not an image\n");
    c.add("structure", "text", d / "text.exr", "1111", "iepl", "not an OpenEXR file", "a text file named .exr");
    fs::create_directories(c.dir() / d / "directory.exr");
    c.add("structure", "directory", d / "directory.exr", "1111", "iepl", "is a directory, not an EXR file",
          "a directory where a file is expected");
    ::mkfifo((c.dir() / d / "fifo.exr").c_str(), 0644);
    c.add("structure", "fifo", d / "fifo.exr", "1111", "iepl", "is not a regular file",
          "a FIFO where a file is expected (reading it would block)");
    fs::create_symlink("no-such-target.exr", c.dir() / d / "dangling.exr");
    c.add("structure", "dangling_link", d / "dangling.exr", "1111", "iepl", "no such file", "a dangling symlink");

    SyntheticExr half = valid_spec();
    half.rank_type = Imf::HALF;
    write_exr(c.dir() / d / "half_ranks.exr", half);
    c.add("structure", "half_ranks", d / "half_ranks.exr", "1111", "iepl", "rank channels are half float",
          "rank channels stored as half floats");
    SyntheticExr uint = valid_spec();
    uint.rank_type = Imf::UINT;
    write_exr(c.dir() / d / "uint_ranks.exr", uint);
    c.add("structure", "uint_ranks", d / "uint_ranks.exr", "1111", "iepl", "is uint; it must be float",
          "rank channels stored as uint");
    SyntheticExr missing = valid_spec();
    missing.skip_layers = {1};
    write_exr(c.dir() / d / "missing_layer.exr", missing);
    c.add("structure", "missing_rank_layer", d / "missing_layer.exr", "1111", "iepl",
          "rank layer CryptoObject01 is missing", "rank layers 00 and 02 without 01");

    for (const auto& [name, bits] : {std::pair<std::string, Id>{"nan", 0x7fc00000u}, {"inf", 0x7f800000u},
                                     {"negative_inf", 0xff800000u}}) {
        SyntheticExr spec = valid_spec();
        spec.pixel = [bits = bits](int x, int y) -> RankList {
            if (x == 2 && y == 2) return {{bits, 1.0f}};
            return {{kA, 1.0f}};
        };
        write_exr(c.dir() / d / (name + "_ids.exr"), spec);
        c.add("structure", name + "_ids", d / (name + "_ids.exr"), "0001", "l", "non-finite",
              fmt::format("an ID whose float bits {:08x} are {}", bits, name));
    }

    SyntheticExr lossy = valid_spec();
    lossy.compression = Imf::DWAA_COMPRESSION;
    write_exr(c.dir() / d / "lossy.exr", lossy);
    c.add("structure", "lossy_compression", d / "lossy.exr", "0001", "iel",
          "rank channels use lossy dwaa compression", "rank channels compressed with DWAA");

    SyntheticExr none = valid_spec();
    none.attributes.clear();
    write_exr(c.dir() / d / "no_metadata.exr", none);
    c.add("structure", "no_metadata", d / "no_metadata.exr", "1111", "iepl", "no Cryptomatte metadata",
          "rank channels without any cryptomatte/ attribute");
}

void windows(Corpus& c) {
    const fs::path d = c.folder("windows");
    const std::string tail(64, '\0');
    constexpr int kHuge = 1'000'000;
    write_bytes(c.dir() / d / "huge_data_window.exr",
                RawHeader::cryptomatte(kHuge, kHuge, kHuge, kHuge, '\0').file(0, tail));
    c.add("windows", "huge_data_window", d / "huge_data_window.exr", "1111", "iepl",
          "data window 1000000x1000000 is too large",
          "a hand-made scanline header claiming a 10^6 x 10^6 data window (no pixels follow)");

    RawHeader tiled = RawHeader::cryptomatte(kHuge, kHuge, kHuge, kHuge, '\0');
    tiled.attribute("tiles", "tiledesc", RawHeader::raw(std::uint32_t{1}) + RawHeader::raw(std::uint32_t{1}) +
                                             std::string(1, '\0'));
    write_bytes(c.dir() / d / "huge_tiled_window.exr", tiled.file(kTiledFlag, tail));
    c.add("windows", "huge_tiled_window", d / "huge_tiled_window.exr", "1111", "iepl",
          "data window 1000000x1000000 is too large",
          "a hand-made tiled header, 1x1 tiles over 10^6 x 10^6 pixels: 10^12 tile offsets");

    write_bytes(c.dir() / d / "huge_display_window.exr",
                RawHeader::cryptomatte(16, 12, kHuge, kHuge, '\0').file(0, tail));
    c.add("windows", "huge_display_window", d / "huge_display_window.exr", "1111", "iepl",
          "display window 1000000x1000000 is too large",
          "a hand-made header with a small data window in a 10^6 x 10^6 display window (mattes cover "
          "the display window)");

    // 30000 x 30000 is under the pixel limit, but its 1x1 tiles need 9 * 10^8 offsets.
    RawHeader many_tiles = RawHeader::cryptomatte(30000, 30000, 30000, 30000, '\0');
    many_tiles.attribute("tiles", "tiledesc",
                         RawHeader::raw(std::uint32_t{1}) + RawHeader::raw(std::uint32_t{1}) + std::string(1, '\0'));
    write_bytes(c.dir() / d / "many_tiles.exr", many_tiles.file(kTiledFlag, tail));
    c.add("windows", "offset_table_too_large", d / "many_tiles.exr", "1111", "iepl",
          "the offset table of 900000000 chunks needs 7200000000 bytes",
          "a hand-made tiled header whose offset table (9 * 10^8 tiles, 7.2 GB) cannot fit in the file");

    RawHeader inverted = RawHeader::cryptomatte(16, 12, 16, 12, '\0');
    inverted.box("dataWindow", 10, 10, 0, 0);  // replaces nothing: OpenEXR sees it twice and keeps the last
    write_bytes(c.dir() / d / "inverted_window.exr", inverted.file(0, tail));
    c.add("windows", "inverted_data_window", d / "inverted_window.exr", "1111", "iepl", "cannot read EXR header",
          "a data window whose max is below its min");

    RawHeader lying = RawHeader::cryptomatte(16, 12, 16, 12, '\0');
    lying.attribute("cryptomatte/abc1234/comment", "string", "x", 2'000'000'000);
    write_bytes(c.dir() / d / "attribute_size_lie.exr", lying.file(0, tail));
    c.add("windows", "attribute_size_lie", d / "attribute_size_lie.exr", "1111", "iepl",
          "claims 2000000000 bytes, but only", "a string attribute that claims 2 * 10^9 bytes in a tiny file");

    RawHeader preview = RawHeader::cryptomatte(16, 12, 16, 12, '\0');
    preview.attribute("preview", "preview", RawHeader::raw(std::uint32_t{65535}) + RawHeader::raw(std::uint32_t{65535}));
    write_bytes(c.dir() / d / "preview_size_lie.exr", preview.file(0, tail));
    c.add("windows", "preview_size_lie", d / "preview_size_lie.exr", "1111", "iepl",
          "header attribute \"preview\" claims a 65535x65535 preview, but only",
          "a preview attribute of 8 bytes claiming 65535 x 65535 pixels (17 GB)");

    RawHeader views = RawHeader::cryptomatte(16, 12, 16, 12, '\0');
    views.attribute("multiView", "stringvector", RawHeader::raw(std::int32_t{1'000'000'000}) + "left");
    write_bytes(c.dir() / d / "stringvector_lie.exr", views.file(0, tail));
    c.add("windows", "stringvector_lie", d / "stringvector_lie.exr", "1111", "iepl",
          "header attribute \"multiView\" holds a string longer than the attribute: it is corrupt",
          "a string vector attribute of 8 bytes whose string claims 10^9 bytes");
}

// Headers OpenEXRCore reads on past, filling in defaults, or reads otherwise than OpenEXR's reader
// does: core reads headers through Core, so each of these must reach OpenEXR's reader, which
// refuses it as before (part_headers.h).
void header_readers(Corpus& c) {
    const fs::path d = c.folder("readers");
    const std::string tail(12 * 8, '\0');
    // OpenEXR's own reason, after "cannot read EXR header: ...": proof that its reader read it.
    const auto add = [&](const std::string& name, const std::string& bytes, const std::string& reason,
                         const std::string& description) {
        write_bytes(c.dir() / d / (name + ".exr"), bytes);
        c.add("readers", name, d / (name + ".exr"), "1111", "iepl", reason, description);
    };
    add("unknown_compression", RawHeader::cryptomatte(16, 12, 16, 12, '\x14').file(0, tail), "Unknown compression type",
        "compression code 20, which OpenEXR 3.1 does not know (OpenEXRCore reads it as ZIP)");

    RawHeader box2f = RawHeader::cryptomatte(16, 12, 16, 12, '\0');
    const std::string box2i = std::string("dataWindow") + '\0' + "box2i" + '\0';
    box2f.bytes.replace(box2f.bytes.find(box2i), box2i.size(), std::string("dataWindow") + '\0' + "box2f" + '\0');
    add("window_of_floats", box2f.file(0, tail), "Unexpected type for image attribute \"dataWindow\"",
        "a dataWindow of type box2f (OpenEXRCore puts in a default window of 64 x 64)");

    RawHeader negative = RawHeader::cryptomatte(16, 12, 16, 12, '\0');
    negative.attribute("frame", "int", RawHeader::raw(std::int32_t{0}), -1);
    add("negative_int_size", negative.file(0, tail), "Invalid size field in header", "an int attribute whose size field is -1");

    const auto part = [](const std::string& name, int display_w) {
        RawHeader h = RawHeader::cryptomatte(16, 12, display_w, 12, '\0');
        h.string("name", name);
        h.string("type", "scanlineimage");
        h.attribute("chunkCount", "int", RawHeader::raw(std::int32_t{12}));
        return h;
    };
    constexpr std::int32_t kMultiPartFlag = 0x1000;
    RawHeader twins;
    twins.bytes = part("a", 16).bytes + '\0' + part("a", 16).bytes + '\0';
    add("parts_of_one_name", twins.file(kMultiPartFlag, tail + tail), "Header name a is not a unique name",
        "two parts both named \"a\"");

    RawHeader unlike;
    unlike.bytes = part("a", 16).bytes + '\0' + part("b", 20).bytes + '\0';
    add("parts_of_two_display_windows", unlike.file(kMultiPartFlag, tail + tail),
        "Header name b has non-conforming shared attributes:  displayWindow",
        "two parts whose display windows differ, which OpenEXR requires them to share");

    add("tiled_and_multipart_flags", part("a", 16).file(kMultiPartFlag | kTiledFlag, tail),
        "Multipart files cannot have the tiled bit set",
        "version flags both tiled and multi-part, which OpenEXR refuses");
}

void metadata(Corpus& c) {
    const fs::path d = c.folder("metadata");
    SyntheticExr twice = valid_spec();
    twice.with_metadata(kManifest, "def5678");
    write_exr(c.dir() / d / "duplicate_type.exr", twice);
    c.add("metadata", "duplicate_type_name", d / "duplicate_type.exr", "0113", "il",
          "both name the type 'CryptoObject'",
          "two metadata keys (abc1234, def5678) that both name CryptoObject; extract and pick list "
          "them by key");

    SyntheticExr unknown = valid_spec();
    unknown.attributes.emplace_back("cryptomatte/abc1234/bogus", "1");
    write_exr(c.dir() / d / "unknown_key.exr", unknown);
    c.add("metadata", "unknown_key", d / "unknown_key.exr", "0003", "iel",
          "unknown metadata attribute 'cryptomatte/abc1234/bogus' ignored", "an unknown cryptomatte/<key>/ field");

    SyntheticExr prefixes = valid_spec();
    prefixes.with_metadata(kManifest, "abc1234", "exr/cryptomatte/");
    write_exr(c.dir() / d / "both_prefixes.exr", prefixes);
    c.add("metadata", "both_prefixes", d / "both_prefixes.exr", "0003", "iel",
          "appears both with and without 'exr/'", "the same key with and without Nuke's exr/ prefix");

    SyntheticExr hash = valid_spec();
    hash.attributes.clear();
    hash.attributes = {{"cryptomatte/abc1234/name", "CryptoObject"},
                       {"cryptomatte/abc1234/hash", "md5"},
                       {"cryptomatte/abc1234/conversion", "uint32_to_float32"},
                       {"cryptomatte/abc1234/manifest", kManifest}};
    write_exr(c.dir() / d / "unsupported_hash.exr", hash);
    c.add("metadata", "unsupported_hash", d / "unsupported_hash.exr", "1111", "iepl", "unsupported hash 'md5'",
          "a hash other than MurmurHash3_32");

    SyntheticExr nameless = valid_spec();
    nameless.attributes = {{"cryptomatte/abc1234/hash", "MurmurHash3_32"},
                           {"cryptomatte/abc1234/conversion", "uint32_to_float32"}};
    write_exr(c.dir() / d / "nameless_key.exr", nameless);
    c.add("metadata", "nameless_key", d / "nameless_key.exr", "1111", "iepl", "no Cryptomatte metadata",
          "a metadata key without a name (and no other type)");

    SyntheticExr bad_manifest = valid_spec();
    bad_manifest.attributes.clear();
    bad_manifest.with_metadata("{\"a\":\"0000000");
    write_exr(c.dir() / d / "bad_manifest.exr", bad_manifest);
    c.add("metadata", "bad_manifest", d / "bad_manifest.exr", "0001", "iepl", "manifest is not valid JSON at byte 13",
          "an embedded manifest cut in the middle of a value");
}

void utf8(Corpus& c) {
    const fs::path d = c.folder("utf8");
    SyntheticExr manifest = valid_spec();
    manifest.attributes.clear();
    manifest.with_metadata("{\"bad\xff\xfe name\":\"" + id_to_hex(kA) + "\"}");
    write_exr(c.dir() / d / "manifest_name.exr", manifest);
    c.add("utf8", "manifest_name", d / "manifest_name.exr", "0001", "iepl", "manifest is not valid JSON",
          "a manifest name with the bytes ff fe, not UTF-8");

    SyntheticExr type = valid_spec();
    type.type_name = "Crypto\xff\xfeObject";
    type.attributes.clear();
    type.with_metadata(kManifest);
    write_exr(c.dir() / d / "type_name.exr", type);
    c.add("utf8", "type_name", d / "type_name.exr", "0000", "-", "",
          "a type (and channel) name with the bytes ff fe; read as bytes");

    write_exr(c.dir() / d / "file_\xff\xfe.exr", valid_spec());
    c.add("utf8", "file_name", d / "file_\xff\xfe.exr", "0000", "-", "", "a file name with the bytes ff fe");
}

void huge(Corpus& c) {
    const fs::path d = c.folder("huge");
    // 1,000,000 names, correctly hashed; the pixels hold three of them.
    {
        std::string json = "{";
        json.reserve(40'000'000);
        for (int i = 0; i < 1'000'000; ++i) {
            if (i) json += ',';
            json += hex_entry(fmt::format("object_{:07d}", i));
        }
        json += '}';
        SyntheticExr spec = valid_spec();
        spec.attributes.clear();
        spec.with_metadata(json);
        spec.pixel = [](int x, int) -> RankList {
            return {{id_from_name(fmt::format("object_{:07d}", x * 1000)), 1.0f}};
        };
        write_exr(c.dir() / d / "million_names.exr", spec);
        c.add("huge", "million_names", d / "million_names.exr", "0003", "-", "",
              fmt::format("an embedded manifest of 1,000,000 names ({} bytes); lint warns of the "
                          "hash collisions such a manifest has", json.size()));
    }
    // Over 100 MB: 400,000 names of 256 bytes.
    {
        std::string json = "{";
        json.reserve(110'000'000);
        const std::string padding(240, 'n');
        for (int i = 0; i < 400'000; ++i) {
            if (i) json += ',';
            json += hex_entry(fmt::format("{}_{:07d}", padding, i));
        }
        json += '}';
        SyntheticExr spec = valid_spec();
        spec.attributes.clear();
        spec.with_metadata(json);
        write_exr(c.dir() / d / "manifest_100mb.exr", spec);
        c.add("huge", "manifest_100mb", d / "manifest_100mb.exr", "0003", "-", "",
              fmt::format("an embedded manifest of {} bytes (400,000 names of 256 bytes)", json.size()));
    }
}

void sidecars(Corpus& c) {
    const auto sidecar_exr = [&](const fs::path& folder, const std::string& name, const std::string& manif_file) {
        SyntheticExr spec = valid_spec();
        spec.attributes = {{"cryptomatte/abc1234/name", "CryptoObject"},
                           {"cryptomatte/abc1234/hash", "MurmurHash3_32"},
                           {"cryptomatte/abc1234/conversion", "uint32_to_float32"},
                           {"cryptomatte/abc1234/manif_file", manif_file}};
        write_exr(c.dir() / folder / name, spec);
        return folder / name;
    };
    const fs::path d = c.folder("sidecars/shot");
    write_bytes(c.dir() / "sidecars/outside.json", kManifest);
    write_bytes(c.dir() / d / "manifest.json", kManifest);

    c.add("sidecars", "valid", sidecar_exr(d, "valid.exr", "manifest.json"), "0000", "-", "",
          "a sidecar manifest beside the image");
    c.add("sidecars", "missing", sidecar_exr(d, "missing.exr", "missing.json"), "0001", "iepl",
          "cannot read sidecar manifest: No such file or directory", "a sidecar that does not exist");
    const fs::path locked = sidecar_exr(d, "unreadable.exr", "unreadable.json");
    write_bytes(c.dir() / d / "unreadable.json", kManifest);
    ::chmod((c.dir() / d / "unreadable.json").c_str(), 0);
    if (::geteuid() == 0)
        c.add("sidecars", "unreadable", locked, "ssss", "-",
              "running as root, which reads a file whatever its mode", "a sidecar with mode 000");
    else
        c.add("sidecars", "unreadable", locked, "0001", "iepl", "cannot read sidecar manifest: Permission denied",
              "a sidecar with mode 000");
    c.add("sidecars", "absolute", sidecar_exr(d, "absolute.exr", (c.dir() / "sidecars/outside.json").string()),
          "1111", "iepl", "is absolute; refused", "an absolute sidecar path (to a file that exists)");
    c.add("sidecars", "dotdot", sidecar_exr(d, "dotdot.exr", "../outside.json"), "1111", "iepl",
          "leaves the image's folder; refused", "a sidecar path ../outside.json");
    c.add("sidecars", "backslash_dotdot", sidecar_exr(d, "backslash.exr", "sub\\..\\..\\outside.json"), "1111",
          "iepl", "leaves the image's folder; refused", "a Windows-style sidecar path sub\\..\\..\\outside.json");
    fs::create_symlink("../outside.json", c.dir() / d / "link.json");
    c.add("sidecars", "symlink_out", sidecar_exr(d, "symlink.exr", "link.json"), "1111", "iepl",
          "leads out of the image's folder through a symlink; refused", "a sidecar that is a symlink out of the folder");
    fs::create_directories(c.dir() / d / "folder.json");
    c.add("sidecars", "directory", sidecar_exr(d, "directory.exr", "folder.json"), "0001", "iepl",
          "sidecar manifest is a directory, not a file", "a sidecar path naming a directory");
    ::mkfifo((c.dir() / d / "fifo.json").c_str(), 0644);
    c.add("sidecars", "fifo", sidecar_exr(d, "fifo.exr", "fifo.json"), "0001", "iepl",
          "sidecar manifest is not a regular file", "a sidecar that is a FIFO (reading it would block)");
    c.add("sidecars", "empty_path", sidecar_exr(d, "empty_path.exr", ""), "0001", "iepl",
          "sidecar manifest path is empty; going on without names", "an empty manif_file");
}

const std::vector<std::pair<std::string, void (*)(Corpus&)>> kGroups = {
    {"structure", structure}, {"windows", windows}, {"metadata", metadata},
    {"utf8", utf8},           {"huge", huge},       {"sidecars", sidecars},
    {"readers", header_readers},
};

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || std::string(argv[1]) == "--help") {
        std::cerr << "usage: corrupt_corpus DIR [GROUP...]\n"
                     "groups: truncated bitflips structure windows metadata utf8 huge sidecars readers\n";
        return 2;
    }
    const fs::path dir = argv[1];
    std::set<std::string> groups(argv + 2, argv + argc);
    const auto wanted = [&](const std::string& g) { return groups.empty() || groups.count(g); };
    try {
        fs::create_directories(dir);
        Corpus corpus(dir);
        const Bases bases = write_bases(corpus);
        if (wanted("truncated")) truncated(corpus, bases);
        if (wanted("bitflips")) bitflips(corpus, bases);
        for (const auto& [name, write] : kGroups)
            if (wanted(name)) write(corpus);
        std::cout << "corrupt_corpus: " << corpus.count() << " cases in " << dir.string() << " (index "
                  << (dir / "cases.tsv").string() << ")\n";
    } catch (const std::exception& e) {
        std::cerr << "corrupt_corpus: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
