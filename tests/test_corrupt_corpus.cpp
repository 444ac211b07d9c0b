// The command over the corrupt-file corpus (tests/corrupt_corpus.cpp, docs/robustness.md):
// for every case, `info`, `info --json`, `extract -s '*'`, `pick` and `lint`, each bounded in
// time (and, outside sanitizer builds, in memory), asserting
// - the documented exit codes, and never a signal or a timeout;
// - on failure, a one-line error naming the file, with the case's reason;
// - no output, and no temporary file, left by a failed extract; exactly the output otherwise;
// - the input folder byte for byte the same afterwards;
// - an output path equal to the input refused.
// Also: outputs equal to an input through another spelling, a hard link or a symlink; a write
// that fails; and a sequence with bad frames, with and without --fail-fast.
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/file.h>
#include <cryptomatte/id.h>
#include <cryptomatte/matte.h>

#if CRYPTOMATTE_HAVE_RENDERER
#include <cryptomatte/render/scene_json.h>
#endif

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

// GCC says __SANITIZE_ADDRESS__; clang says __has_feature(address_sanitizer).
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// Every run is bounded: a hang fails as exit code 124 (timeout's), well before ctest's limit.
constexpr int kSeconds = kSanitized ? 120 : 30;
// Address space per run, outside sanitizer builds (ASan reserves terabytes of shadow memory):
// a file that made the command allocate what a corrupt header claims fails here.
constexpr long kMemoryKb = 3L * 1024 * 1024;

struct Case {
    std::string group;
    std::string name;
    std::string file;  // as given to the command: relative to the corpus folder
    std::string codes;
    std::string checked_in;
    std::string message;
    std::string description;
};

// The command, run in `cwd`, bounded in time and memory.
CommandResult cli(const fs::path& cwd, const std::vector<std::string>& args) {
    std::string script = "cd \"$1\" && shift && ";
    if (!kSanitized) script += "ulimit -v " + std::to_string(kMemoryKb) + " && ";
    script += "exec timeout " + std::to_string(kSeconds) + " \"$@\"";
    std::vector<std::string> argv = {"-c", script, "sh", cwd.string(), CRYPTOMATTE_CLI};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_command("/bin/sh", argv);
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(text);
    while (std::getline(in, part, separator)) parts.push_back(part);
    return parts;
}

// Writes `groups` of the corpus into `dir` and reads its index.
std::vector<Case> generate(const fs::path& dir, const std::vector<std::string>& groups) {
    std::vector<std::string> args = {dir.string()};
    args.insert(args.end(), groups.begin(), groups.end());
    const CommandResult r = run_command(CRYPTOMATTE_CORRUPT_CORPUS, args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream index(dir / "cases.tsv");
    std::vector<Case> cases;
    for (std::string line; std::getline(index, line);) {
        const std::vector<std::string> f = split(line, '\t');
        if (f.size() != 7) {
            ADD_FAILURE() << "bad index line: " << line;
            continue;
        }
        cases.push_back({f[0], f[1], f[2], f[3], f[4], f[5], f[6]});
    }
    EXPECT_FALSE(cases.empty());
    return cases;
}

// Every path under `dir` with its type and, for regular files, its bytes.
using Snapshot = std::map<std::string, std::string>;
Snapshot snapshot(const fs::path& dir) {
    Snapshot files;
    for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
        const fs::file_status status = it->symlink_status();
        std::string& entry = files[fs::relative(it->path(), dir).string()];
        entry = std::to_string(static_cast<int>(status.type())) + ":" +
                std::to_string(static_cast<int>(status.permissions())) + ":";
        if (fs::is_symlink(status)) entry += fs::read_symlink(it->path()).string();
        if (fs::is_regular_file(status)) {
            std::ifstream in(it->path(), std::ios::binary);
            entry += std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        }
    }
    return files;
}

std::vector<std::string> listing(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

std::string describe(const std::string& command, const Case& c, const CommandResult& r) {
    return command + " on " + c.group + "/" + c.name + " (" + c.description + "): exit " +
           std::to_string(r.exit_code) + "\n--- stdout ---\n" + r.out.substr(0, 2000) + "\n--- stderr ---\n" +
           r.err.substr(0, 2000);
}

// What holds for every run of every command.
void check_run(const std::string& command, char expected, const Case& c, const CommandResult& r,
               bool warnings_only_allowed) {
    const std::string what = describe(command, c, r);
    const bool allowed = r.exit_code == 0 || r.exit_code == 1 || (warnings_only_allowed && r.exit_code == 3);
    EXPECT_TRUE(allowed) << "not a documented exit code (a signal, a timeout or a usage error): " << what;
    if (expected != '*') EXPECT_EQ(r.exit_code, expected - '0') << what;
    // Errors and warnings are single lines, always in the tool's own form.
    for (const std::string& line : split(r.err, '\n'))
        EXPECT_TRUE(line.starts_with("cryptomatte: error: ") || line.starts_with("cryptomatte: warning: "))
            << "stray stderr line \"" << line << "\": " << what;
    if (r.exit_code == 1) {
        // Named: on stderr for every command; info and lint may say it in their report instead.
        const bool on_stderr = r.err.find("cryptomatte: error: " + c.file) != std::string::npos;
        const bool report = command.starts_with("info") || command == "lint";
        const bool in_report = report && r.out.find(c.file) != std::string::npos &&
                               (r.out.find("error: ") != std::string::npos ||
                                r.out.find("\"problem\": \"") != std::string::npos);
        EXPECT_TRUE(on_stderr || in_report) << "the failure does not name the file: " << what;
    }
}

void check_message(const std::string& command, char letter, const Case& c, const CommandResult& r) {
    if (c.checked_in.find(letter) == std::string::npos || c.message.empty()) return;
    EXPECT_NE((r.out + r.err).find(c.message), std::string::npos)
        << "expected \"" << c.message << "\": " << describe(command, c, r);
}

// Runs every command over every case of `groups`.
void run_corpus(const std::vector<std::string>& groups) {
    TempDir dir;
    const fs::path corpus = dir / "corpus";
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const std::vector<Case> cases = generate(corpus, groups);
    const Snapshot before = snapshot(corpus);

    std::vector<std::string> skipped;  // cases this machine cannot make (as root: a mode-000 file)
    for (const Case& c : cases) {
        if (c.codes == "ssss") {
            skipped.push_back(c.group + "/" + c.name + ": " + c.message);
            continue;
        }
        ASSERT_EQ(c.codes.size(), 4u) << c.name;
        SCOPED_TRACE(c.group + "/" + c.name);
        const bool huge = c.group == "huge";

        const CommandResult info = cli(corpus, {"info", c.file});
        check_run("info", c.codes[0], c, info, false);
        check_message("info", 'i', c, info);

        const fs::path folder = out / (c.group + "-" + c.name);
        fs::create_directories(folder);
        const fs::path matte = folder / "matte.exr";
        const CommandResult extract = cli(corpus, {"extract", c.file, "-s", "*", "-o", matte.string()});
        check_run("extract", c.codes[1], c, extract, false);
        check_message("extract", 'e', c, extract);
        const std::vector<std::string> written = listing(folder);
        if (extract.exit_code == 0)
            EXPECT_EQ(written, std::vector<std::string>{"matte.exr"}) << describe("extract", c, extract);
        else
            EXPECT_TRUE(written.empty()) << "a failed extract left " << written.size()
                                         << " files: " << describe("extract", c, extract);

        const CommandResult pick = cli(corpus, {"pick", c.file, "2", "2"});
        check_run("pick", c.codes[2], c, pick, false);
        check_message("pick", 'p', c, pick);

        const CommandResult lint = cli(corpus, {"lint", c.file});
        check_run("lint", c.codes[3], c, lint, true);
        check_message("lint", 'l', c, lint);

        if (huge) continue;  // each run reads the whole manifest; the four above suffice
        const CommandResult json = cli(corpus, {"info", "--json", c.file});
        check_run("info --json", c.codes[0], c, json, false);
        try {
            const nlohmann::json j = nlohmann::json::parse(json.out);
            ASSERT_EQ(j.at("files").size(), 1u);
            EXPECT_TRUE(j["files"][0].contains("types") || j["files"][0].contains("error"))
                << describe("info --json", c, json);
        } catch (const std::exception& e) {
            ADD_FAILURE() << "info --json is not JSON (" << e.what() << "): " << describe("info --json", c, json);
        }

        // The input as the output: refused, and the input left as it was (checked below).
        const CommandResult self = cli(corpus, {"extract", c.file, "-s", "*", "-o", c.file});
        check_run("extract -o INPUT", '1', c, self, false);
        if (c.codes[1] == '0')
            EXPECT_NE(self.err.find("the output would overwrite"), std::string::npos)
                << describe("extract -o INPUT", c, self);
    }

    // Nothing was written, renamed, removed or left behind in the inputs' folders.
    const Snapshot after = snapshot(corpus);
    EXPECT_EQ(before.size(), after.size());
    for (const auto& [path, entry] : before) {
        const auto it = after.find(path);
        if (it == after.end()) ADD_FAILURE() << path << " was removed";
        else EXPECT_TRUE(it->second == entry) << path << " was modified";
    }
    for (const auto& [path, entry] : after)
        if (!before.count(path)) ADD_FAILURE() << path << " was created in the input folder";
    // Every other case ran and was checked above; the test says it is not whole.
    if (!skipped.empty()) GTEST_SKIP() << "not run here: " << skipped.front();
}

}  // namespace

TEST(CorruptCorpus, TruncatedFiles) { run_corpus({"truncated"}); }
TEST(CorruptCorpus, BitFlips) { run_corpus({"bitflips"}); }
TEST(CorruptCorpus, StructureAndWindows) { run_corpus({"structure", "windows"}); }
// Headers OpenEXRCore would read otherwise than OpenEXR's reader: OpenEXR's reader reads them.
TEST(CorruptCorpus, HeadersCoreReadsOtherwise) { run_corpus({"readers"}); }
TEST(CorruptCorpus, MetadataAndUtf8) { run_corpus({"metadata", "utf8"}); }
TEST(CorruptCorpus, Sidecars) { run_corpus({"sidecars"}); }
TEST(CorruptCorpus, HugeManifests) { run_corpus({"huge"}); }

// An output that is an input under another name, through a hard link or a symlink, or the
// sidecar manifest, is refused; a write that fails leaves nothing behind.
TEST(CorruptCorpus, OutputsNeverOverwriteInputsNorStayHalfWritten) {
    TempDir dir;
    const fs::path corpus = dir / "corpus";
    generate(corpus, {"sidecars"});
    fs::create_hard_link(corpus / "valid/scanline.exr", corpus / "hardlink.exr");
    fs::create_symlink("valid/scanline.exr", corpus / "symlink.exr");
    const Snapshot before = snapshot(corpus);
    for (const std::string& output : {"valid/../valid/scanline.exr", "./valid/scanline.exr", "hardlink.exr",
                                      "symlink.exr"}) {
        const CommandResult r = cli(corpus, {"extract", "valid/scanline.exr", "-s", "a", "-o", output});
        EXPECT_EQ(r.exit_code, 1) << output;
        EXPECT_TRUE(r.err.starts_with("cryptomatte: error: " + output + ": the output would overwrite "))
            << r.err;
        EXPECT_TRUE(r.err.ends_with(" input; choose another path\n")) << r.err;
    }
    // A sidecar is never an image: its extension alone refuses it, before any work.
    const CommandResult sidecar = cli(corpus, {"extract", "sidecars/shot/valid.exr", "-s", "a", "-o",
                                                "sidecars/shot/manifest.json"});
    EXPECT_EQ(sidecar.exit_code, 2);
    EXPECT_NE(sidecar.err.find("sidecars/shot/manifest.json: unknown output extension .json"),
              std::string::npos) << sidecar.err;

    // A format nothing can write: the error names the output, and no temporary file stays.
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const CommandResult bad = cli(corpus, {"extract", "valid/scanline.exr", "-s", "a", "-o",
                                           (out / "matte.nosuchformat").string()});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_EQ(bad.err, "cryptomatte: error: extract: " + (out / "matte.nosuchformat").string() +
                           ": unknown output extension .nosuchformat (use .exr, .png, .tif); see 'cryptomatte "
                           "extract --help'\n");
    EXPECT_TRUE(listing(out).empty());
    // The output folder cannot be made (a file is in the way): refused before any work.
    std::ofstream(out / "a_file") << "x";
    const CommandResult missing = cli(corpus, {"extract", "valid/scanline.exr", "-s", "a", "-o",
                                               (out / "a_file/folder/m.exr").string()});
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_NE(missing.err.find("cannot make the output folder"), std::string::npos) << missing.err;
    fs::remove(out / "a_file");
    EXPECT_TRUE(snapshot(corpus) == before);
}

// One bad frame does not stop the batch: every failure (a truncated file, half ranks, a frame
// not on disk) is listed at the end, the other frames are written, and nothing partial is
// left; --fail-fast stops at the first.
TEST(CorruptCorpus, SequenceWithBadFrames) {
    TempDir dir;
    const fs::path corpus = dir / "corpus";
    generate(corpus, {"truncated", "structure"});
    const fs::path shot = dir / "shot";
    const fs::path out = dir / "out";
    fs::create_directories(shot);
    fs::create_directories(out);
    for (int f : {1, 3, 5}) fs::copy_file(corpus / "valid/scanline.exr", shot / ("s." + std::to_string(f) + ".exr"));
    std::string truncated;
    for (const auto& entry : fs::directory_iterator(corpus / "truncated"))
        if (entry.path().filename().string().starts_with("scanline_") &&
            fs::file_size(entry.path()) > 1100 && (truncated.empty() || entry.path().string() < truncated))
            truncated = entry.path().string();
    ASSERT_FALSE(truncated.empty());
    fs::copy_file(truncated, shot / "s.2.exr");
    fs::copy_file(corpus / "structure/half_ranks.exr", shot / "s.4.exr");
    const Snapshot before = snapshot(shot);

    const CommandResult all = cli(dir.path(), {"extract", "shot/s.#.exr", "--frames", "1-6", "-s", "a", "-o",
                                               "out/m.#.exr"});
    EXPECT_EQ(all.exit_code, 1);
    EXPECT_EQ(listing(out), (std::vector<std::string>{"m.1.exr", "m.3.exr", "m.5.exr"}));
    const auto listed = all.err.find("cryptomatte: error: 3 of 6 frames failed:\n");
    ASSERT_NE(listed, std::string::npos) << all.err;
    const std::string tail = all.err.substr(listed);
    EXPECT_NE(tail.find("  frame 2: shot/s.2.exr: CryptoObject: cannot read pixels"), std::string::npos) << tail;
    EXPECT_NE(tail.find("  frame 4: shot/s.4.exr: CryptoObject: rank channels are half float"), std::string::npos) << tail;
    EXPECT_NE(tail.find("  frame 6: shot/s.6.exr: no such file\n"), std::string::npos) << tail;
    EXPECT_TRUE(tail.ends_with("no such file\n")) << "the listing comes last: " << all.err;

    const CommandResult lint = cli(dir.path(), {"lint", "shot/s.#.exr", "--frames", "1-6"});
    EXPECT_EQ(lint.exit_code, 1);
    // The truncated frame is a finding (incomplete), the missing one a failed frame.
    EXPECT_NE(lint.err.find("cryptomatte: error: 1 of 6 frames failed:\n"), std::string::npos) << lint.err;
    EXPECT_NE(lint.out.find("shot/s.2.exr: error: part 0 is incomplete: "), std::string::npos) << lint.out;

    for (const auto& entry : fs::directory_iterator(out)) fs::remove(entry.path());
    const CommandResult fast = cli(dir.path(), {"extract", "shot/s.#.exr", "--frames", "1-6", "-s", "a", "-o",
                                                "out/m.#.exr", "--fail-fast", "--parallel-frames", "1"});
    EXPECT_EQ(fast.exit_code, 1);
    EXPECT_EQ(listing(out), std::vector<std::string>{"m.1.exr"});
    EXPECT_NE(fast.err.find("cryptomatte: error: 1 of 6 frames failed, 4 not run (fail-fast):\n  frame 2: "),
              std::string::npos) << fast.err;
    EXPECT_TRUE(snapshot(shot) == before);
}

// The library itself, from a file and from memory: hand-made headers whose sizes lie are
// refused before OpenEXR reads them (and allocates what they claim), with the same reason.
TEST(CorruptCorpus, HeaderSizesAreCheckedBeforeOpenExrReadsThem) {
    TempDir dir;
    const fs::path corpus = dir / "corpus";
    std::size_t checked = 0;
    for (const Case& c : generate(corpus, {"windows", "truncated"})) {
        if (c.codes != "1111" || c.file.find("inverted") != std::string::npos) continue;
        SCOPED_TRACE(c.file);
        const fs::path path = corpus / c.file;
        std::ifstream in(path, std::ios::binary);
        const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
        for (bool memory : {false, true}) {
            try {
                if (memory) CryptomatteFile::open_memory(bytes, c.file);
                else CryptomatteFile::open(path);
                ADD_FAILURE() << "opened";
            } catch (const Error& e) {
                EXPECT_EQ(e.file(), memory ? c.file : path.string());
                EXPECT_NE(e.reason().find(c.message), std::string::npos) << e.what();
            }
        }
        ++checked;
    }
    EXPECT_GT(checked, 20u);
}

// Two metadata keys that name the same type: a warning, and the type is chosen by its key.
TEST(CorruptCorpus, DuplicateTypeNamesAreChosenByKey) {
    TempDir dir;
    generate(dir.path(), {"metadata"});
    const CryptomatteFile file = CryptomatteFile::open(dir / "metadata/duplicate_type.exr");
    ASSERT_EQ(file.warnings().size(), 1u);
    EXPECT_EQ(file.warnings()[0].message,
              "metadata keys 'abc1234' and 'def5678' both name the type 'CryptoObject'; choose one by its "
              "key");
    try {
        file.type("CryptoObject");
        ADD_FAILURE() << "an ambiguous name was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.reason(), "2 types have this name; choose one by its metadata key");
    }
    EXPECT_EQ(file.type("def5678").metadata.key, "def5678");
    EXPECT_EQ(file.type("abc1234").metadata.key, "abc1234");
}

// A multi-part file's parts have their own name and type attributes: not metadata that
// differs between parts (that warning made lint exit 3 on every multi-part file).
TEST(CorruptCorpus, PartNamesAreNotMetadata) {
    TempDir dir;
    generate(dir.path(), {"structure"});
    const CryptomatteFile file = CryptomatteFile::open(dir / "valid/multipart.exr");
    EXPECT_EQ(file.part_count(), 3);
    EXPECT_TRUE(file.warnings().empty()) << file.warnings().front().text();
    EXPECT_EQ(file.type("CryptoObject").rank_count(), 6u);
}

// Inputs the fuzzers found, kept in tests/fuzz/corpus/ too. Under the sanitizers (scripts/
// test-sanitized) undefined behaviour aborts, so these fail there if the bug comes back.
TEST(FuzzRegressions, WindowSizesNeverOverflow) {
    // Windows of 2839377347 x 3811660503 pixels: their product overflowed int64 in the check.
    const fs::path seed = fs::path(CRYPTOMATTE_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_exr/regression_window_overflow.exr";
    std::ifstream in(seed, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    ASSERT_FALSE(bytes.empty());
    EXPECT_THROW(CryptomatteFile::open_memory(bytes, "seed.exr"), Error);
}

TEST(FuzzRegressions, ShortUncompressedChunksAreErrorsFromMemoryToo) {
    // An uncompressed 8976x12 part whose chunks claim fewer bytes than a line holds. Read from
    // memory, OpenEXR 3.1 decoded straight from the stream's bytes and read past their end
    // (SEGV under ASan); the file on disk gave an error. Both now give the same one.
    const fs::path seed =
        fs::path(CRYPTOMATTE_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_exr/regression_short_uncompressed_chunk.exr";
    std::ifstream in(seed, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    ASSERT_EQ(bytes.size(), 2634u);
    const auto matte_error = [](const CryptomatteFile& file) -> std::string {
        const CryptomatteType& type = file.types().at(0);
        IdSet ids;
        for (const ManifestEntry& entry : type.manifest->entries()) ids.insert(entry.id);
        try {
            (void)compute_matte(file, type, ids, MatteOptions{});
        } catch (const Error& e) {
            return e.reason();
        }
        return "no error";
    };
    const std::string from_memory = matte_error(CryptomatteFile::open_memory(bytes, seed.string()));
    const std::string from_disk = matte_error(CryptomatteFile::open(seed));
    EXPECT_EQ(from_memory, from_disk);
    EXPECT_EQ(from_memory.rfind("cannot read pixels in rows 0..11: ", 0), 0u) << from_memory;
}

TEST(FuzzRegressions, CompressionBytesOutOfRangeAreNeverCastToTheEnum) {
    // The sidecar sample with its compression byte mutated to a value no compression has. The
    // header-size check looked its lines per chunk up by casting the byte to Imf::Compression
    // first (UBSan: not a valid value for the type); it compares the byte now, and the file
    // opens the same way from memory and from disk (OpenEXR decides about the part later).
    const fs::path seed = fs::path(CRYPTOMATTE_SOURCE_DIR) /
                          "tests/fuzz/corpus/fuzz_exr/regression_compression_byte_out_of_range.exr";
    std::ifstream in(seed, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    ASSERT_EQ(bytes.size(), 17529u);
    const auto open_error = [&](bool memory) -> std::string {
        try {
            if (memory) (void)CryptomatteFile::open_memory(bytes, seed.string());
            else (void)CryptomatteFile::open(seed);
        } catch (const Error& e) {
            return e.reason();
        }
        return "opened";
    };
    EXPECT_EQ(open_error(true), open_error(false));
    EXPECT_EQ(open_error(true), "opened");
}

TEST(FuzzRegressions, HugeTilesAreRefusedBeforeOpenExrAllocatesThem) {
    // A 16x12 tiled part whose tiles claim 4x7602180 pixels: OpenEXR allocated 1.8 GB of tile
    // buffers for it, and fuzz_exr timed out freeing them under ASan.
    const fs::path seed = fs::path(CRYPTOMATTE_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_exr/regression_huge_tiles.exr";
    std::ifstream in(seed, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    ASSERT_EQ(bytes.size(), 11769u);
    for (const bool memory : {true, false}) {
        try {
            if (memory) (void)CryptomatteFile::open_memory(bytes, seed.string());
            else (void)CryptomatteFile::open(seed);
            ADD_FAILURE() << "opened";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()), seed.string() + ": tiles of 4x7602180 pixels are larger than the image "
                                                             "and than 4194304 pixels; refused");
        }
    }
}

#if CRYPTOMATTE_HAVE_RENDERER
TEST(FuzzRegressions, SceneNumbersTooLargeAreErrors) {
    // nlohmann throws out_of_range, not parse_error, for a number beyond a double: it escaped
    // parse_scene and terminated the process.
    for (const char* text : {"{\"camera\": {\"fov\": 1e999}}",
                             "333333333333333333333333333333e3333333333333333e*"}) {
        try {
            render::parse_scene(text, "scene.json");
            ADD_FAILURE() << "parsed " << text;
        } catch (const Error& e) {
            EXPECT_EQ(e.file(), "scene.json");
            EXPECT_NE(e.reason().find("invalid JSON: number overflow parsing"), std::string::npos) << e.what();
        }
    }
}
#endif
