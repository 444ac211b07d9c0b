#include "batch.h"
#include "console.h"

#include <cryptomatte/file.h>
#include <cryptomatte/lint.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/error.h>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>

namespace cryptomatte::cli {

BatchConsole BatchConsole::standard() {
    return {[](std::string_view text) {
                std::fwrite(text.data(), 1, text.size(), stdout);
                std::fflush(stdout);  // before the bar is redrawn on stderr
            },
            write_stderr, stderr_is_terminal};
}

BatchThreads plan_batch_threads(std::size_t frames, int parallel_frames, int budget) {
    budget = std::max(1, budget);
    const int wanted = parallel_frames > 0 ? parallel_frames : budget;
    const int frame_count = static_cast<int>(std::min<std::size_t>(frames, 1'000'000));
    BatchThreads plan;
    plan.workers = std::clamp(wanted, 1, std::max(1, frame_count));
    plan.threads_per_frame = std::max(1, budget / plan.workers);
    return plan;
}

CryptomatteFile FrameContext::open(OpenOptions options) const {
    options.threads = threads;
    return CryptomatteFile::open(input.path, options);
}

void FrameContext::out(std::string_view text) { chunks_.push_back({false, std::string(text)}); }

void FrameContext::err(std::string_view text) { chunks_.push_back({true, std::string(text)}); }

void FrameContext::warn(const Warnings& warnings) {
    if (strict && !warnings.empty()) {
        const Warning& w = warnings.front();
        // What a warning becomes under --strict: an error with the warning's code.
        throw Error(w.file.empty() ? input.path.string() : w.file, w.type, w.message,
                    w.code.empty() ? "warning" : w.code);
    }
    for (const Warning& w : warnings) {
        if (w.code == kMatchesNothing || w.code == kNotInManifest) matched_nothing_ = true;
        err(fmt::format("cryptomatte: warning: {}\n", w.text()));
    }
}

int batch_exit_code(const BatchSummary& summary) { return summary.ok() ? 0 : 1; }

std::string failure_listing(const BatchSummary& summary) {
    if (summary.failures.empty()) return {};
    std::string text = fmt::format("cryptomatte: error: {} of {} frame{} failed",
                                   summary.failures.size(), summary.total,
                                   summary.total == 1 ? "" : "s");
    if (summary.not_run > 0) text += fmt::format(", {} not run (fail-fast)", summary.not_run);
    text += ":\n";
    for (const FrameFailure& f : summary.failures) {
        if (f.frame)
            text += fmt::format("  frame {}: {}\n", *f.frame, error_text(f.error));
        else
            text += fmt::format("  {}\n", error_text(f.error));
    }
    return text;
}

std::string matched_nothing_listing(const BatchSummary& summary) {
    if (summary.matched_nothing.empty()) return {};
    std::string text = fmt::format("cryptomatte: warning: {} of {} frame{}: a selection entry matched nothing:\n",
                                   summary.matched_nothing.size(), summary.total, summary.total == 1 ? "" : "s");
    for (const SequenceFrame& f : summary.matched_nothing)
        text += f.frame ? fmt::format("  frame {}: {}\n", *f.frame, f.path.string())
                        : fmt::format("  {}\n", f.path.string());
    return text;
}

namespace {

Error frame_error(const SequenceFrame& input) {
    try {
        throw;
    } catch (const Error& e) {
        return e.with_context(input.path.string());
    } catch (const std::exception& e) {
        return Error(input.path.string(), {}, e.what());
    } catch (...) {
        return Error(input.path.string(), {}, "unknown error");
    }
}

// The code of the exception being handled (see FrameFailure::code).
std::string current_error_code() {
    try {
        throw;
    } catch (const Error& e) {
        return e.code().empty() ? "error" : e.code();
    } catch (...) {
        return "error";
    }
}

// One frame's outcome, kept until every earlier frame has been printed.
struct FrameOutcome {
    bool done = false;  // ran; frames fail_fast left out never are
    std::vector<FrameContext::Chunk> chunks;
    std::optional<Error> error;
    std::string code;
    bool matched_nothing = false;
};

// The progress bar of a batch, as its options and console ask.
ProgressBar batch_progress_bar(std::size_t frames, const BatchOptions& options) {
    ProgressOptions progress_options;
    progress_options.label = options.label;
    progress_options.quiet = options.quiet;
    // A bar for one file would only be noise.
    const bool terminal = frames > 1 && options.console.err_is_terminal && options.console.err_is_terminal();
    progress_options.is_terminal = [terminal] { return terminal; };
    progress_options.write = options.console.err;
    progress_options.now = options.now;
    progress_options.min_interval = options.progress_interval;
    return ProgressBar(frames, progress_options);
}

// Runs one frame and returns what it printed and how it ended.
FrameOutcome run_frame(const SequenceFrame& input, std::size_t index, const std::function<void(FrameContext&)>& fn,
                       const BatchOptions& options, int threads) {
    FrameContext context(input, index, threads, options.strict);
    FrameOutcome outcome;
    try {
        fn(context);
    } catch (...) {
        outcome.error = frame_error(input);
        outcome.code = current_error_code();
    }
    if (options.verbose)
        for (const AcceleratorReport& report : context.accelerators())
            context.err(fmt::format("cryptomatte: verbose: {}: {}\n", report.file, report.text()));
    outcome.done = true;
    outcome.chunks = std::move(context.chunks());
    outcome.matched_nothing = context.matched_nothing();
    return outcome;
}

// The summary's counts and lists from the outcomes, in frame order.
void summarise(const std::vector<SequenceFrame>& frames, const std::vector<FrameOutcome>& outcomes,
               BatchSummary& summary) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const FrameOutcome& o = outcomes[i];
        if (!o.done)
            ++summary.not_run;
        else if (o.error)
            summary.failures.push_back({frames[i].frame, frames[i].path, *o.error, o.code});
        else
            ++summary.succeeded;
        if (o.done && !o.error && o.matched_nothing) summary.matched_nothing.push_back(frames[i]);
    }
}

}  // namespace

BatchSummary run_batch_frames(const std::vector<SequenceFrame>& frames,
                              const std::function<void(FrameContext&)>& fn,
                              const BatchOptions& options) {
    const std::size_t n = frames.size();
    BatchSummary summary;
    summary.total = n;
    summary.threads = plan_batch_threads(n, options.parallel_frames, thread_count(options.threads));
    if (n == 0) return summary;
    const bool is_sequence = n > 1 || frames.front().frame.has_value();
    const BatchConsole& console = options.console;
    ProgressBar bar = batch_progress_bar(n, options);

    std::vector<FrameOutcome> outcomes(n);
    std::mutex mutex;  // guards outcomes, counts, the console and the bar
    std::size_t next_print = 0;
    std::size_t completed = 0;
    std::size_t failed = 0;
    std::atomic<bool> stop{false};  // fail_fast: frames not started yet are not run

    // Prints every finished frame that has no unprinted frame before it. Locked.
    auto print_ready = [&] {
        bool cleared = false;
        auto write = [&](bool to_err, std::string_view text) {
            if (!cleared) bar.clear();  // lines go above the bar, never through it
            cleared = true;
            (to_err ? console.err : console.out)(text);
        };
        for (; next_print < n && outcomes[next_print].done; ++next_print) {
            FrameOutcome& outcome = outcomes[next_print];
            for (const FrameContext::Chunk& chunk : outcome.chunks) write(chunk.to_err, chunk.text);
            if (outcome.error) write(true, fmt::format("cryptomatte: error: {}\n", error_text(*outcome.error)));
            outcome.chunks = {};
        }
    };

    {
        const std::lock_guard lock(mutex);
        bar.update(0);
    }
    // One frame per chunk of core's shared pool, the chunks handed out as threads come free.
    // Each takes the next frame only while nothing has stopped the batch (--fail-fast), so the
    // frames that ran are always the first ones, and the rest are not run.
    std::atomic<std::size_t> next_frame{0};
    parallel_chunks(0, static_cast<int>(n), 1, summary.threads.workers, [&](int, int, int) {
        if (stop.load()) return;
        const std::size_t i = next_frame.fetch_add(1);
        if (i >= n) return;
        FrameOutcome outcome = run_frame(frames[i], i, fn, options, summary.threads.threads_per_frame);
        const std::lock_guard lock(mutex);
        ++completed;
        if (outcome.error) {
            ++failed;
            if (options.fail_fast) stop = true;
        }
        outcomes[i] = std::move(outcome);
        print_ready();
        bar.update(completed, failed);
    });
    bar.finish();

    summarise(frames, outcomes, summary);
    if (options.print_failures && is_sequence && !summary.matched_nothing.empty())
        console.err(matched_nothing_listing(summary));
    if (options.print_failures && is_sequence && !summary.failures.empty())
        console.err(failure_listing(summary));
    return summary;
}

}  // namespace cryptomatte::cli
