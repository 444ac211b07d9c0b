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
#include <thread>

namespace cryptomatte::cli {

BatchConsole BatchConsole::standard() {
    return {[](std::string_view text) {
                std::fwrite(text.data(), 1, text.size(), stdout);
                std::fflush(stdout);  // before the bar is redrawn on stderr
            },
            write_stderr, stderr_is_terminal};
}

BatchThreads plan_batch_threads(std::size_t frames, int parallel_frames, int threads,
                                unsigned hardware) {
    const int budget = threads > 0 ? threads : static_cast<int>(std::max(1u, hardware));
    const int wanted = parallel_frames > 0 ? parallel_frames : budget;
    const int frame_count = static_cast<int>(std::min<std::size_t>(frames, 1'000'000));
    BatchThreads plan;
    plan.workers = std::clamp(wanted, 1, std::max(1, frame_count));
    plan.threads_per_frame = std::max(1, budget / plan.workers);
    return plan;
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

struct Slot {
    bool done = false;
    std::vector<FrameContext::Chunk> chunks;
    std::optional<Error> error;
    std::string code;
    bool matched_nothing = false;
};

}  // namespace

BatchSummary run_batch_frames(const std::vector<SequenceFrame>& frames,
                              const std::function<void(FrameContext&)>& fn,
                              const BatchOptions& options) {
    const std::size_t n = frames.size();
    BatchSummary summary;
    summary.total = n;
    summary.threads = plan_batch_threads(n, options.parallel_frames, options.threads,
                                         std::thread::hardware_concurrency());
    if (n == 0) return summary;
    const bool is_sequence = n > 1 || frames.front().frame.has_value();
    const BatchConsole& console = options.console;

    ProgressOptions progress_options;
    progress_options.label = options.label;
    progress_options.quiet = options.quiet;
    // A bar for one file would only be noise.
    const bool terminal = n > 1 && console.err_is_terminal && console.err_is_terminal();
    progress_options.is_terminal = [terminal] { return terminal; };
    progress_options.write = console.err;
    progress_options.now = options.now;
    progress_options.min_interval = options.progress_interval;
    ProgressBar bar(n, progress_options);

    std::vector<Slot> slots(n);
    std::mutex mutex;  // guards slots, counts, the console and the bar
    std::size_t next_print = 0;
    std::size_t completed = 0;
    std::size_t failed = 0;
    std::atomic<std::size_t> next_frame{0};
    std::atomic<bool> stop{false};

    // Prints every finished frame that has no unprinted frame before it. Locked.
    auto print_ready = [&] {
        bool cleared = false;
        auto write = [&](bool to_err, std::string_view text) {
            if (!cleared) bar.clear();  // lines go above the bar, never through it
            cleared = true;
            (to_err ? console.err : console.out)(text);
        };
        for (; next_print < n && slots[next_print].done; ++next_print) {
            Slot& slot = slots[next_print];
            for (const FrameContext::Chunk& chunk : slot.chunks) write(chunk.to_err, chunk.text);
            if (slot.error)
                write(true, fmt::format("cryptomatte: error: {}\n", error_text(*slot.error)));
            slot.chunks = {};
        }
    };

    auto worker = [&] {
        while (!stop.load()) {
            const std::size_t i = next_frame.fetch_add(1);
            if (i >= n) return;
            FrameContext context(frames[i], i, summary.threads.threads_per_frame, options.strict);
            std::optional<Error> error;
            std::string code;
            try {
                fn(context);
            } catch (...) {
                error = frame_error(frames[i]);
                code = current_error_code();
            }
            if (options.verbose)
                for (const AcceleratorReport& report : context.accelerators())
                    context.err(fmt::format("cryptomatte: verbose: {}: {}\n", report.file, report.text()));
            const std::lock_guard lock(mutex);
            Slot& slot = slots[i];
            slot.done = true;
            slot.chunks = std::move(context.chunks());
            slot.matched_nothing = context.matched_nothing();
            ++completed;
            if (error) {
                ++failed;
                if (options.fail_fast) stop = true;
                slot.error = std::move(error);
                slot.code = std::move(code);
            }
            print_ready();
            bar.update(completed, failed);
        }
    };

    {
        const std::lock_guard lock(mutex);
        bar.update(0);
    }
    // Frames on core's shared pool; each worker takes the next frame until none are left.
    parallel_chunks(0, summary.threads.workers, 1, summary.threads.workers, [&](int, int, int) { worker(); });

    // Frames are taken in order, so the ones that ran are a prefix; all have been printed.
    const std::size_t started = std::min(next_frame.load(), n);
    bar.finish();
    summary.not_run = n - started;
    for (std::size_t i = 0; i < started; ++i) {
        if (slots[i].error)
            summary.failures.push_back({frames[i].frame, frames[i].path, *slots[i].error, slots[i].code});
        else
            ++summary.succeeded;
        if (!slots[i].error && slots[i].matched_nothing) summary.matched_nothing.push_back(frames[i]);
    }
    if (options.print_failures && is_sequence && !summary.matched_nothing.empty())
        console.err(matched_nothing_listing(summary));
    if (options.print_failures && is_sequence && !summary.failures.empty())
        console.err(failure_listing(summary));
    return summary;
}

}  // namespace cryptomatte::cli
