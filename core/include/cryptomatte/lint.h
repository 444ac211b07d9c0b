// Validation of Cryptomatte files: each finding graded, for `cryptomatte lint` and for
// pipelines that check renders before they reach compositing.
#pragma once

#include <cryptomatte/file.h>

#include <map>
#include <string>
#include <vector>

namespace cryptomatte {

enum class Severity { Info, Warning, Error };
const char* to_string(Severity severity) noexcept;

struct Finding {
    Severity severity = Severity::Info;
    std::string code;   // stable, kebab-case: "half-ranks", "coverage-above-one", ...
    std::string type;  // the Cryptomatte type; empty for file-level findings
    std::string message;
};

struct LintOptions {
    // How far above 1 a pixel's coverage may sum before "coverage-above-one" (Blender writes
    // sums up to 1.16 from its filter).
    double coverage_tolerance = 1e-3;
    std::vector<std::string> ignore;  // finding codes left out
    // Blender's coverage-above-one stays a warning (--strict); else, in a file Blender wrote
    // (CryptomatteFile::software), it is an info: Cycles writes sums above 1 behind transparency.
    bool strict = false;
};

// Header checks, manifest checks and a scan of every rank pixel of each usable type (the whole
// data window, overscan included), on up to `threads` threads (0: every core).
std::vector<Finding> lint_file(const CryptomatteFile& file, const LintOptions& options = {}, int threads = 0);

// Across a sequence on disk: the frames missing between its first and last ("missing-frames",
// an error). `frames` are the frames found.
std::vector<Finding> lint_missing_frames(const std::vector<int>& frames);

// Across a sequence: a type whose rank count changes between frames (the spec asks for
// the same count on every frame). `ranks[i]` maps type names to rank counts for frame
// `frames[i]`.
std::vector<Finding> lint_rank_counts(const std::vector<int>& frames,
                                      const std::vector<std::map<std::string, std::size_t>>& ranks);

}  // namespace cryptomatte
