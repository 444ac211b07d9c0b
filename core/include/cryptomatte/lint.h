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
    std::string layer;  // empty for file-level findings
    std::string message;
};

// Header checks, manifest checks and a scan of every rank pixel of each usable type.
std::vector<Finding> lint_file(const CryptomatteFile& file, int threads = 0);

// Across a sequence: a type whose rank count changes between frames (the spec asks for
// the same count on every frame). `ranks[i]` maps type names to rank counts for frame
// `frames[i]`.
std::vector<Finding> lint_rank_counts(const std::vector<int>& frames,
                                      const std::vector<std::map<std::string, std::size_t>>& ranks);

}  // namespace cryptomatte
