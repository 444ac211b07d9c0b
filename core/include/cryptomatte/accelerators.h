// Which accelerated path did the work, and why one declined. Core has three: the chunk decoder,
// which reads rank channels, the chunk writer, which writes EXR outputs, and the manifest
// parser's pieces, which parse a large manifest on several threads. Each declines
// only for a reason listed in docs/performance.md ("When a fast path declines"), given here as
// a stable code; the slower path (OpenEXR's own reader or writer, or one parse of the whole
// manifest) then gives the same result.
// Hosts show the reports (`--verbose`, `--json`) so that no fast path declines unseen, and
// tests assert which path ran.
#pragma once

#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

inline constexpr std::string_view kChunkDecoder = "chunk-decoder";
inline constexpr std::string_view kChunkWriter = "chunk-writer";
// A large manifest parsed in pieces on several threads (Manifest::parse).
inline constexpr std::string_view kManifestPieces = "manifest-pieces";

struct AcceleratorReport {
    std::string accelerator;  // kChunkDecoder, kChunkWriter or kManifestPieces
    std::string file;         // the file read, or the output written (never a temporary)
    std::string decline;      // empty when the fast path ran; else a code, e.g. "turned-off"
    std::string detail;       // the decline in words: "the parts layout is written by OpenEXR"

    bool used() const noexcept { return decline.empty(); }
    // "chunk-writer: used", or "chunk-writer: declined (multi-part): the parts layout ..."
    std::string text() const;
    bool operator==(const AcceleratorReport&) const = default;
};

// Collects the reports of the work the thread that makes it does while it lives, including the
// work handed to core's pool (parallel.h), so frames run side by side each get their own. Logs
// nest: an inner one takes the reports of its scope and passes each to the outer one as well.
// Made and destroyed on one thread, in nested order.
class AcceleratorLog {
public:
    AcceleratorLog();
    ~AcceleratorLog();
    AcceleratorLog(const AcceleratorLog&) = delete;
    AcceleratorLog& operator=(const AcceleratorLog&) = delete;

    // In the order made, each distinct report once (a type's ranks are read in two passes).
    std::vector<AcceleratorReport> reports() const;
    // The reports of one accelerator.
    std::vector<AcceleratorReport> reports(std::string_view accelerator) const;

    void add(const AcceleratorReport& report);

private:
    mutable std::mutex mutex_;
    std::vector<AcceleratorReport> reports_;
    AcceleratorLog* outer_;
};

}  // namespace cryptomatte
