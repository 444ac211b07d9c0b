// One error convention for the whole library: functions that fail throw
// cryptomatte::Error, which carries the file, the Cryptomatte type and the reason, so
// every host can print the same actionable "FILE: TYPE: reason" line.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// Where a failure is: the file and the Cryptomatte type, as far as they are known. Functions
// that work on something from a file take one, so that what they report is complete when made.
struct Location {
    std::string file;
    std::string type;
};

// What a host may add to an error, in its own terms: core's reasons never name a host's flags,
// so the CLI says "(with -l)" for ChooseType and Python could say "type=...".
enum class HostHint {
    None,
    ChooseType,      // several types, or none of the name asked for: the host's way to name one
    AllowHalfRanks,  // half-float ranks refused: the host's way to decode them anyway
};

class Error : public std::runtime_error {
public:
    // `code`: a stable name of the kind of failure, for pipelines (`not-found`, `not-exr`,
    // `bad-header`, ...); empty for most. Set where the error is made, never patched later.
    Error(std::string file, std::string type, std::string reason, std::string code = {},
          HostHint hint = HostHint::None);
    explicit Error(std::string reason) : Error({}, {}, std::move(reason)) {}

    const std::string& file() const noexcept { return file_; }
    // The name of the Cryptomatte type, e.g. "CryptoObject"; empty when none applies.
    const std::string& type() const noexcept { return type_; }
    const std::string& reason() const noexcept { return reason_; }
    const std::string& code() const noexcept { return code_; }
    HostHint hint() const noexcept { return hint_; }

    // A copy with the file and type filled in where they were still empty, for
    // callers that know the context a lower level did not; the code and hint are kept.
    Error with_context(const std::string& file, const std::string& type = {}) const;
    // A copy with another reason (a temporary file's name hidden, say), keeping the rest.
    Error with_reason(std::string reason) const;

private:
    std::string file_;
    std::string type_;
    std::string reason_;
    std::string code_;
    HostHint hint_ = HostHint::None;
};

// A type asked for that is not there, ambiguous, or not given where several exist. Hosts
// may add how to choose one (the CLI names its -l flag); the reason names no host's flags.
class UnknownType : public Error {
public:
    UnknownType(std::string file, std::string type, std::string reason)
        : Error(std::move(file), std::move(type), std::move(reason), "unknown-type", HostHint::ChooseType) {}
};

// Something recoverable that a person should still hear about (a repaired manifest,
// a suspicious channel). Collected, never printed by the library itself.
struct Warning {
    std::string file;
    std::string type;  // the Cryptomatte type's name; empty for file-level warnings
    std::string message;
    // A stable name for tools that classify warnings (lint's finding codes); empty for most.
    std::string code = {};

    // "FILE: TYPE: message", leaving out empty parts.
    std::string text() const;
};

using Warnings = std::vector<Warning>;

// Joins the non-empty parts with ": ".
std::string join_location(const std::string& file, const std::string& type,
                          const std::string& message);

// "Did you mean": the names close to one a person typed (a type, a manifest name, an option),
// for the reasons of errors and warnings.
// Those of `candidates` a typo away from `wanted`, in their order.
std::vector<std::string> similar_names(std::string_view wanted, const std::vector<std::string>& candidates);

// "a", "a or b", "a, b or c".
std::string or_list(const std::vector<std::string>& names);

}  // namespace cryptomatte
