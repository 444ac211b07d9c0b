// Running a command over the frames of a sequence: a few frames at a time in parallel,
// their output printed in frame order, one bad frame never stopping the others (unless
// fail_fast), the failures listed at the end. See docs/sequences.md.
#pragma once

#include "progress.h"

#include <cryptomatte/accelerators.h>
#include <cryptomatte/error.h>
#include <cryptomatte/file.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/sequence.h>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace cryptomatte::cli {

// Where a batch prints; tests swap in strings.
struct BatchConsole {
    std::function<void(std::string_view)> out;  // stdout (flushed per write)
    std::function<void(std::string_view)> err;  // stderr
    std::function<bool()> err_is_terminal;      // decides the progress bar

    static BatchConsole standard();  // stdout, stderr, isatty(2)
};

struct BatchOptions {
    // Frames processed at once; 0: min(frames, threads).
    int parallel_frames = 0;
    // The whole thread budget, shared by the frames in flight (-j); 0: every core.
    int threads = 0;
    bool fail_fast = false;  // start no new frame after the first failure
    bool strict = false;     // every warning fails its frame (--strict)
    bool quiet = false;      // no progress bar
    // After each frame, one "cryptomatte: verbose: FILE: chunk-decoder: used" line per fast
    // path report (accelerators.h) on stderr: which path read and wrote, and why one declined.
    bool verbose = false;
    std::string label;       // the progress bar's label, e.g. "extract"
    // Print "N of M frames failed:" and one line per failure after the batch. Only ever
    // for sequences: a single file's error has already been printed.
    bool print_failures = true;
    BatchConsole console = BatchConsole::standard();
    // The progress bar's clock and throttle, injectable for tests.
    std::function<ProgressClock::time_point()> now = ProgressClock::now;
    std::chrono::milliseconds progress_interval{100};
};

// How the thread budget is split: `workers` frames at once, each allowed
// `threads_per_frame` threads of its own (for compute_matte and friends).
struct BatchThreads {
    int workers = 1;
    int threads_per_frame = 1;
};
// `budget` is the batch's thread_count(threads): what -j allows, else every core.
BatchThreads plan_batch_threads(std::size_t frames, int parallel_frames, int budget);

// What a per-frame function sees. Its output is buffered and printed when every earlier
// frame has been printed, so a batch prints in frame order whatever finished first;
// write through here, never to stdout/stderr directly.
class FrameContext {
public:
    FrameContext(const SequenceFrame& input, std::size_t index, int threads, bool strict = false)
        : input(input), index(index), threads(threads), strict(strict) {}

    const SequenceFrame& input;  // frame number (for a sequence) and path
    const std::size_t index;     // position in the batch
    const int threads;           // threads this frame may use itself
    const bool strict;           // warnings are errors

    // The frame's file, its manifests parsed on the frame's threads.
    CryptomatteFile open(OpenOptions options = {}) const;

    void out(std::string_view text);  // to stdout
    void err(std::string_view text);  // to stderr
    // "cryptomatte: warning: FILE: TYPE: message" lines on stderr. With --strict, the
    // first warning is thrown as the frame's Error instead: commands warn before they write,
    // so a strict frame never leaves an output.
    void warn(const Warnings& warnings);
    bool matched_nothing() const noexcept { return matched_nothing_; }
    // Which fast paths this frame's work took so far, and why any declined (for --json).
    std::vector<AcceleratorReport> accelerators() const { return accelerators_.reports(); }

    // What was written, in order; the runner takes it to print.
    struct Chunk {
        bool to_err;
        std::string text;
    };
    std::vector<Chunk>& chunks() noexcept { return chunks_; }

private:
    std::vector<Chunk> chunks_;
    bool matched_nothing_ = false;
    AcceleratorLog accelerators_;  // made on the frame's thread: the frame's work reports here
};

struct FrameFailure {
    std::optional<int> frame;
    std::filesystem::path path;
    Error error;  // its file filled in with the frame's path when it was empty
    // Machine-readable: "unknown-type", a type problem's code ("half-ranks", ...), a warning's
    // code under --strict ("no-match", ...), else "error".
    std::string code = "error";
};

struct BatchSummary {
    std::size_t total = 0;
    std::size_t succeeded = 0;
    std::size_t not_run = 0;             // left out by fail_fast
    std::vector<FrameFailure> failures;  // in frame order
    // Frames that succeeded although an entry of their selection matched nothing.
    std::vector<SequenceFrame> matched_nothing;
    BatchThreads threads;                // how the batch ran

    bool ok() const noexcept { return failures.empty() && not_run == 0; }
};

// 0 when every frame succeeded, else 1 (kFailure).
int batch_exit_code(const BatchSummary& summary);

// The end-of-batch listing, "" without failures:
//   cryptomatte: error: 2 of 10 frames failed:
//     frame 1003: shot.1003.exr: CryptoObject: reason
// with ", 6 not run (fail-fast)" before the colon when frames were left out.
std::string failure_listing(const BatchSummary& summary);

// The end-of-batch listing of frames where a selection entry matched nothing, "" without:
//   cryptomatte: warning: 2 of 10 frames: a selection entry matched nothing:
//     frame 1003: shot.1003.exr
std::string matched_nothing_listing(const BatchSummary& summary);

// The untyped core of run_batch: `fn` runs once per frame; a throw fails that frame.
BatchSummary run_batch_frames(const std::vector<SequenceFrame>& frames,
                              const std::function<void(FrameContext&)>& fn,
                              const BatchOptions& options = {});

template <typename T>
struct BatchResult {
    BatchSummary summary;
    std::vector<std::optional<T>> results;  // results[i] for frames[i]; empty if it failed
};

// Runs `fn(FrameContext&)` for every frame. A cryptomatte::Error (or any exception) fails
// that frame: it is printed in frame order as "cryptomatte: error: ..." and collected.
// Returns the summary and, when `fn` returns a value, each frame's value in frame order.
template <typename Fn>
auto run_batch(const std::vector<SequenceFrame>& frames, Fn&& fn,
               const BatchOptions& options = {}) {
    using T = std::invoke_result_t<Fn&, FrameContext&>;
    if constexpr (std::is_void_v<T>) {
        return run_batch_frames(frames, std::forward<Fn>(fn), options);
    } else {
        BatchResult<T> result;
        result.results.resize(frames.size());
        // Each frame writes only its own slot, so no lock is needed.
        result.summary = run_batch_frames(
            frames, [&](FrameContext& context) { result.results[context.index] = fn(context); },
            options);
        return result;
    }
}

}  // namespace cryptomatte::cli
