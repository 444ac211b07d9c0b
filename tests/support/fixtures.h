// Test support shared by the test files: the names a, b and c and their IDs, manifests of
// names, the bundled samples, the text of the Error a call throws, and (in CLI tests) running
// `cryptomatte`.
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/id.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iterator>
#include <string>

#ifdef CRYPTOMATTE_CLI
#include "support/run_command.h"
#include <vector>
#endif

namespace cryptomatte::test {

// A file's bytes, to check that an input is never touched.
inline std::string file_bytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

inline const Id kA = id_from_name("a");
inline const Id kB = id_from_name("b");
inline const Id kC = id_from_name("c");

// A manifest's JSON of plain names (no quotes or backslashes), each with its own ID:
// manifest_of({"a", "b"}) is {"a":"<hex of a>","b":"<hex of b>"}.
inline std::string manifest_of(std::initializer_list<const char*> names) {
    std::string json = "{";
    for (const char* name : names)
        json += (json.size() > 1 ? ",\"" : "\"") + std::string(name) + "\":\"" + id_to_hex(id_from_name(name)) + "\"";
    return json + "}";
}

// The official Psyop samples, bundled in samples/psyop (tests never read ../shared).
inline const std::filesystem::path kSamples = std::filesystem::path(CRYPTOMATTE_SOURCE_DIR) / "samples/psyop";
inline const std::string kCornell = (kSamples / "cornellBox_CryptoWildcard.0001.exr").string();
inline const std::string kSpecial = (kSamples / "special_chars.exr").string();
inline const std::string kMulti = (kSamples / "multichannel.exr").string();
inline const std::string kSidecar = (kSamples / "sidecar_manifest.exr").string();

// What `f` throws as cryptomatte::Error, "(no error)" when it returns.
inline std::string error_text(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

#ifdef CRYPTOMATTE_CLI
// The built `cryptomatte` with `args`.
inline CommandResult cli(const std::vector<std::string>& args) { return run_command(CRYPTOMATTE_CLI, args); }
#endif

}  // namespace cryptomatte::test
