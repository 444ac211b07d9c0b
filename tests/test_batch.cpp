#include "batch.h"
#include "progress.h"

#include <cryptomatte/parallel.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

using namespace cryptomatte;
using namespace cryptomatte::cli;
using namespace std::chrono_literals;

namespace {

std::vector<SequenceFrame> frames(int first, int last) {
    std::vector<SequenceFrame> out;
    for (int f = first; f <= last; ++f) out.push_back({f, "shot." + std::to_string(f) + ".exr"});
    return out;
}

// A console that records into strings, with the terminal check forced.
struct Captured {
    std::mutex mutex;
    std::string out;
    std::string err;

    BatchConsole console(bool terminal) {
        return {[this](std::string_view t) { const std::lock_guard l(mutex); out += t; },
                [this](std::string_view t) { const std::lock_guard l(mutex); err += t; },
                [terminal] { return terminal; }};
    }
};

// A clock that moves only when told, so elapsed and ETA are exact.
struct FakeClock {
    std::atomic<long long> ms{0};
    std::function<ProgressClock::time_point()> now() {
        return [this] { return ProgressClock::time_point(std::chrono::milliseconds(ms.load())); };
    }
};

std::size_t count_of(const std::string& text, const std::string& piece) {
    std::size_t n = 0;
    for (std::size_t at = text.find(piece); at != std::string::npos; at = text.find(piece, at + 1))
        ++n;
    return n;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Failures

TEST(Batch, FailuresAreCollectedAndListedWithoutStopping) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(false);
    options.parallel_frames = 3;
    std::atomic<int> ran{0};
    const BatchSummary summary = run_batch(frames(1001, 1010), [&](FrameContext& frame) {
        ++ran;
        if (frame.input.frame == 1003) throw Error("", "CryptoObject", "rank 2 is missing");
        if (frame.input.frame == 1007) throw std::runtime_error("out of memory");
    }, options);

    EXPECT_EQ(ran.load(), 10);
    EXPECT_EQ(summary.total, 10u);
    EXPECT_EQ(summary.succeeded, 8u);
    EXPECT_EQ(summary.not_run, 0u);
    ASSERT_EQ(summary.failures.size(), 2u);
    EXPECT_EQ(summary.failures[0].frame, 1003);
    EXPECT_EQ(summary.failures[0].path, "shot.1003.exr");
    // The frame's path fills the file the Error left empty.
    EXPECT_EQ(summary.failures[0].error.file(), "shot.1003.exr");
    EXPECT_EQ(summary.failures[0].error.type(), "CryptoObject");
    EXPECT_EQ(summary.failures[0].error.reason(), "rank 2 is missing");
    EXPECT_EQ(summary.failures[1].frame, 1007);
    EXPECT_STREQ(summary.failures[1].error.what(), "shot.1007.exr: out of memory");
    EXPECT_FALSE(summary.ok());
    EXPECT_EQ(batch_exit_code(summary), 1);

    const std::string listing = "cryptomatte: error: 2 of 10 frames failed:\n"
                                "  frame 1003: shot.1003.exr: CryptoObject: rank 2 is missing\n"
                                "  frame 1007: shot.1007.exr: out of memory\n";
    EXPECT_EQ(failure_listing(summary), listing);
    // Each error when its frame's turn comes, then the listing; no progress bar.
    EXPECT_EQ(captured.err, "cryptomatte: error: shot.1003.exr: CryptoObject: rank 2 is missing\n"
                            "cryptomatte: error: shot.1007.exr: out of memory\n" +
                                listing);
    EXPECT_EQ(captured.out, "");
}

TEST(Batch, KeepsTheFileAnErrorAlreadyNames) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(false);
    const BatchSummary summary = run_batch(frames(1, 2), [](FrameContext& frame) {
        if (frame.index == 1) throw Error("shot.2.manifest.json", "", "not JSON");
        throw 42;  // not even an exception
    }, options);
    ASSERT_EQ(summary.failures.size(), 2u);
    EXPECT_STREQ(summary.failures[0].error.what(), "shot.1.exr: unknown error");
    EXPECT_STREQ(summary.failures[1].error.what(), "shot.2.manifest.json: not JSON");
}

TEST(Batch, FailFastStopsAtTheFirstFailureWithOneWorker) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(false);
    options.parallel_frames = 1;
    options.fail_fast = true;
    std::vector<int> ran;
    const BatchSummary summary = run_batch(frames(1, 10), [&](FrameContext& frame) {
        ran.push_back(*frame.input.frame);
        if (frame.input.frame == 3) throw Error("", "", "bad");
    }, options);

    EXPECT_EQ(ran, std::vector<int>({1, 2, 3}));
    EXPECT_EQ(summary.succeeded, 2u);
    EXPECT_EQ(summary.failures.size(), 1u);
    EXPECT_EQ(summary.not_run, 7u);
    EXPECT_EQ(batch_exit_code(summary), 1);
    EXPECT_EQ(captured.err, "cryptomatte: error: shot.3.exr: bad\n"
                            "cryptomatte: error: 1 of 10 frames failed, 7 not run (fail-fast):\n"
                            "  frame 3: shot.3.exr: bad\n");
}

TEST(Batch, FailFastWithWorkersStartsNothingNewAfterAFailure) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(false);
    options.parallel_frames = 2;
    options.fail_fast = true;
    std::atomic<int> ran{0};
    const BatchSummary summary = run_batch(frames(1, 100), [&](FrameContext& frame) {
        ++ran;
        if (frame.index == 0) throw Error("", "", "bad");
        std::this_thread::sleep_for(1ms);
    }, options);
    EXPECT_LT(ran.load(), 100);
    EXPECT_EQ(summary.succeeded + summary.failures.size() + summary.not_run, 100u);
    EXPECT_EQ(summary.succeeded + summary.failures.size(), static_cast<std::size_t>(ran.load()));
    EXPECT_EQ(summary.failures.front().frame, 1);
}

TEST(Batch, SingleFileFailsWithoutAListing) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(true);  // and no bar for one file either
    const std::vector<SequenceFrame> single = {{std::nullopt, "a.exr"}};
    const BatchSummary summary = run_batch(
        single, [](FrameContext&) { throw Error("", "", "not an OpenEXR file"); }, options);
    EXPECT_EQ(batch_exit_code(summary), 1);
    EXPECT_EQ(captured.err, "cryptomatte: error: a.exr: not an OpenEXR file\n");
    EXPECT_EQ(failure_listing(summary),
              "cryptomatte: error: 1 of 1 frame failed:\n  a.exr: not an OpenEXR file\n");
}

TEST(Batch, SuccessAndEmpty) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(false);
    const BatchSummary summary = run_batch(frames(1, 4), [](FrameContext&) {}, options);
    EXPECT_TRUE(summary.ok());
    EXPECT_EQ(summary.succeeded, 4u);
    EXPECT_EQ(batch_exit_code(summary), 0);
    EXPECT_EQ(failure_listing(summary), "");
    EXPECT_EQ(captured.err, "");

    const BatchSummary none =
        run_batch(std::vector<SequenceFrame>{}, [](FrameContext&) {}, options);
    EXPECT_EQ(none.total, 0u);
    EXPECT_EQ(batch_exit_code(none), 0);
}

// ---------------------------------------------------------------------------------------
// Order

TEST(Batch, PrintsAndReturnsInFrameOrderWhateverFinishesFirst) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(false);
    options.parallel_frames = 4;
    std::mutex mutex;
    std::vector<int> finished;
    const auto result = run_batch(frames(1, 8), [&](FrameContext& frame) {
        // The first frames are the slowest, so they finish last.
        std::this_thread::sleep_for(std::chrono::milliseconds(frame.index < 2 ? 300 : 0));
        frame.out(fmt::format("frame {} out\n", *frame.input.frame));
        frame.warn({Warning{frame.input.path.string(), "L", "repaired"}});
        {
            const std::lock_guard lock(mutex);
            finished.push_back(*frame.input.frame);
        }
        return *frame.input.frame * 10;
    }, options);

    EXPECT_NE(finished.front(), 1);  // the test means something: completion order differed
    EXPECT_EQ(result.summary.succeeded, 8u);
    ASSERT_EQ(result.results.size(), 8u);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(result.results[i], (i + 1) * 10);
    std::string out, err;
    for (int f = 1; f <= 8; ++f) {
        out += fmt::format("frame {} out\n", f);
        err += fmt::format("cryptomatte: warning: shot.{}.exr: L: repaired\n", f);
    }
    EXPECT_EQ(captured.out, out);
    EXPECT_EQ(captured.err, err);
}

TEST(Batch, TypedResultsAreEmptyForFailedFrames) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(false);
    const auto result = run_batch(frames(1, 3), [](FrameContext& frame) -> std::string {
        if (frame.index == 1) throw Error("", "", "bad");
        return frame.input.path.string();
    }, options);
    ASSERT_EQ(result.results.size(), 3u);
    EXPECT_EQ(result.results[0], "shot.1.exr");
    EXPECT_EQ(result.results[1], std::nullopt);
    EXPECT_EQ(result.results[2], "shot.3.exr");
}

// ---------------------------------------------------------------------------------------
// Threads

TEST(Batch, PlanThreads) {
    auto plan = [](std::size_t frames, int parallel, int budget) {
        const BatchThreads t = plan_batch_threads(frames, parallel, budget);
        return std::pair(t.workers, t.threads_per_frame);
    };
    EXPECT_EQ(plan(10, 0, 8), std::pair(8, 1));   // min(frames, cores)
    EXPECT_EQ(plan(3, 0, 8), std::pair(3, 2));    // spare cores go to each frame
    EXPECT_EQ(plan(1, 0, 16), std::pair(1, 16));  // one frame gets them all
    EXPECT_EQ(plan(10, 0, 4), std::pair(4, 1));   // -j caps the frames in flight
    EXPECT_EQ(plan(10, 2, 8), std::pair(2, 4));
    EXPECT_EQ(plan(10, 4, 2), std::pair(4, 1));   // asked-for frames win over the budget
    EXPECT_EQ(plan(2, 6, 8), std::pair(2, 4));    // never more workers than frames
    EXPECT_EQ(plan(0, 0, 8), std::pair(1, 8));
    EXPECT_EQ(plan(10, 0, 1), std::pair(1, 1));   // one core
}

TEST(Batch, ThreadsZeroMeansEveryCoreAsEverywhere) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(false);
    const BatchSummary one = run_batch(frames(1, 1), [](FrameContext& frame) {
        EXPECT_EQ(frame.threads, thread_count(0));
    }, options);
    EXPECT_EQ(one.threads.workers, 1);
    EXPECT_EQ(one.threads.threads_per_frame, thread_count(0));
    options.threads = 1;
    const BatchSummary capped = run_batch(frames(1, 4), [](FrameContext& frame) { EXPECT_EQ(frame.threads, 1); }, options);
    EXPECT_EQ(capped.threads.workers, 1);
    EXPECT_EQ(capped.succeeded, 4u);
}

TEST(Batch, RunsAtMostTheWorkersAtOnceAndTellsEachFrameItsThreads) {
    Captured captured;
    BatchOptions options;
    options.console = captured.console(false);
    options.parallel_frames = 3;
    options.threads = 6;
    std::atomic<int> running{0};
    std::atomic<int> peak{0};
    std::atomic<int> bad_threads{0};
    const BatchSummary summary = run_batch(frames(1, 12), [&](FrameContext& frame) {
        const int now = ++running;
        int seen = peak.load();
        while (now > seen && !peak.compare_exchange_weak(seen, now)) {}
        if (frame.threads != 2) ++bad_threads;
        std::this_thread::sleep_for(20ms);
        --running;
    }, options);
    EXPECT_EQ(summary.threads.workers, 3);
    EXPECT_EQ(summary.threads.threads_per_frame, 2);
    EXPECT_EQ(bad_threads.load(), 0);
    EXPECT_LE(peak.load(), 3);
    EXPECT_GE(peak.load(), 2);  // really in parallel
    EXPECT_EQ(summary.succeeded, 12u);
}

// ---------------------------------------------------------------------------------------
// Progress

TEST(Progress, ForcedOnShowsCountsPercentElapsedAndEta) {
    Captured captured;
    FakeClock clock;
    BatchOptions options;
    options.console = captured.console(true);
    options.parallel_frames = 1;
    options.label = "extract";
    options.now = clock.now();
    options.progress_interval = 0ms;  // draw every update, for the test
    const BatchSummary summary = run_batch(frames(1, 10), [&](FrameContext&) {
        clock.ms += 2000;  // each frame takes 2 s
    }, options);
    EXPECT_TRUE(summary.ok());

    const std::string& err = captured.err;
    EXPECT_EQ(err.rfind("\rextract [--------------------] 0/10   0%  elapsed 0:00  ETA --:--", 0),
              0u);
    EXPECT_NE(err.find("\rextract [######--------------] 3/10  30%  elapsed 0:06  ETA 0:14"),
              std::string::npos);
    EXPECT_NE(err.find("\rextract [##########----------] 5/10  50%  elapsed 0:10  ETA 0:10"),
              std::string::npos);
    const std::string last = "\rextract [####################] 10/10 100%  elapsed 0:20  ETA 0:00";
    // The last update and finish() both draw it; then one newline ends the bar.
    ASSERT_GE(err.size(), last.size() + 1);
    EXPECT_EQ(err.substr(err.size() - last.size() - 1), last + "\n");
    EXPECT_EQ(count_of(err, "\n"), 1u);
    EXPECT_EQ(captured.out, "");
}

TEST(Progress, LinesArePrintedAboveTheBar) {
    Captured captured;
    FakeClock clock;
    BatchOptions options;
    options.console = captured.console(true);
    options.parallel_frames = 1;
    options.label = "info";
    options.now = clock.now();
    options.progress_interval = 0ms;
    run_batch(frames(1, 3), [&](FrameContext& frame) {
        clock.ms += 1000;
        if (frame.index == 1) throw Error("", "", "bad");
    }, options);

    const std::string bar0 = "info [--------------------] 0/3   0%  elapsed 0:00  ETA --:--";
    const std::string bar1 = "info [######--------------] 1/3  33%  elapsed 0:01  ETA 0:02";
    const std::string bar2 =
        "info [#############-------] 2/3  66%  elapsed 0:02  ETA 0:01  1 failed";
    const std::string bar3 =
        "info [####################] 3/3 100%  elapsed 0:03  ETA 0:00  1 failed";
    const std::string expected =
        "\r" + bar0 +
        "\r" + bar1 + " " +                                 // padded over bar0's "--:--"
        "\r" + std::string(bar1.size() + 1, ' ') + "\r" +  // cleared ...
        "cryptomatte: error: shot.2.exr: bad\n" +          // ... for the error line
        "\r" + bar2 + "\r" + bar3 + "\r" + bar3 + "\n" +
        "cryptomatte: error: 1 of 3 frames failed:\n  frame 2: shot.2.exr: bad\n";
    EXPECT_EQ(captured.err, expected);
}

TEST(Progress, OffWhenNotATerminalOrQuiet) {
    for (const bool terminal : {false, true}) {
        Captured captured;
        BatchOptions options;
        options.console = captured.console(terminal);
        options.quiet = terminal;  // a terminal but --quiet
        options.progress_interval = 0ms;
        run_batch(frames(1, 5), [](FrameContext& frame) { frame.out("x\n"); }, options);
        EXPECT_EQ(captured.err, "") << "terminal " << terminal;
        EXPECT_EQ(captured.out, "x\nx\nx\nx\nx\n");
    }
}

TEST(Progress, ThrottledToTheInterval) {
    std::string written;
    FakeClock clock;
    ProgressOptions options;
    options.is_terminal = [] { return true; };
    options.write = [&](std::string_view t) { written += t; };
    options.now = clock.now();
    options.min_interval = 100ms;
    ProgressBar bar(100, options);
    ASSERT_TRUE(bar.enabled());
    for (int done = 0; done < 100; ++done) {  // 100 updates over 990 ms
        bar.update(static_cast<std::size_t>(done));
        clock.ms += 10;
    }
    EXPECT_EQ(count_of(written, "\r"), 10u);  // at 0, 100, ..., 900 ms
    bar.finish();
    EXPECT_EQ(count_of(written, "\r"), 11u);  // finish draws whatever the throttle says
    EXPECT_NE(written.find("] 99/100  99%  elapsed 0:01  ETA 0:01\n"), std::string::npos);
    bar.finish();  // once
    bar.update(5);
    EXPECT_EQ(count_of(written, "\r"), 11u);
}

TEST(Progress, DisabledBarWritesNothing) {
    std::string written;
    ProgressOptions options;
    options.is_terminal = [] { return false; };
    options.write = [&](std::string_view t) { written += t; };
    {
        ProgressBar bar(3, options);
        EXPECT_FALSE(bar.enabled());
        bar.update(1);
        bar.clear();
    }  // the destructor finishes
    EXPECT_EQ(written, "");
}

TEST(Progress, EtaAndDurations) {
    FakeClock clock;
    ProgressOptions options;
    options.is_terminal = [] { return true; };
    options.write = [](std::string_view) {};
    options.now = clock.now();
    ProgressBar bar(3, options);
    bar.update(1);
    clock.ms = 10'001;  // 10 s for one frame: 20.002 s left, shown rounded up
    EXPECT_EQ(bar.line(), "[######--------------] 1/3  33%  elapsed 0:10  ETA 0:21");

    EXPECT_EQ(format_duration(std::chrono::seconds(0)), "0:00");
    EXPECT_EQ(format_duration(std::chrono::seconds(7)), "0:07");
    EXPECT_EQ(format_duration(std::chrono::seconds(754)), "12:34");
    EXPECT_EQ(format_duration(std::chrono::seconds(3723)), "1:02:03");
    EXPECT_EQ(format_duration(std::chrono::seconds(-5)), "0:00");
}
