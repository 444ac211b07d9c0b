// The execution model: core's one shared pool. Every index runs once, slots are private,
// errors come back to the caller, nested calls finish, and mattes computed from several
// threads at once, with different thread counts, equal the serial ones.
#include "support/fixtures.h"

#include <cryptomatte/file.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/parallel.h>

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

TEST(Parallel, EveryIndexOnceInChunksOfTheGrain) {
    for (const int threads : {1, 2, 3, 0}) {
        for (const int grain : {1, 7, 64}) {
            std::vector<std::atomic<int>> seen(1000);
            std::atomic<int> bad_chunks{0};
            parallel_chunks(0, 1000, grain, threads, [&](int from, int to, int slot) {
                if (to - from > grain || (from % grain) != 0 || slot < 0 || slot >= thread_count(threads))
                    ++bad_chunks;
                for (int i = from; i < to; ++i) ++seen[static_cast<std::size_t>(i)];
            });
            EXPECT_EQ(bad_chunks.load(), 0) << threads << " threads, grain " << grain;
            for (const auto& s : seen) ASSERT_EQ(s.load(), 1) << threads << " threads, grain " << grain;
        }
    }
    parallel_chunks(5, 5, 1, 0, [](int, int, int) { FAIL() << "an empty range runs nothing"; });
}

TEST(Parallel, NoTwoChunksShareASlotAtOnce) {
    std::vector<std::atomic<int>> busy(static_cast<std::size_t>(thread_count(0)));
    std::atomic<int> clashes{0};
    parallel_chunks(0, 200, 1, 0, [&](int, int, int slot) {
        if (busy[static_cast<std::size_t>(slot)].fetch_add(1) != 0) ++clashes;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        --busy[static_cast<std::size_t>(slot)];
    });
    EXPECT_EQ(clashes.load(), 0);
}

TEST(Parallel, TheFirstErrorComesBackAndLaterChunksDoNotStart) {
    // The other chunks take 200 us each, so running all of them takes at least a second: far
    // longer than the failure takes to be seen. With chunks that cost nothing, one thread could
    // finish all of them while the other was still unwinding its first exception.
    std::atomic<int> ran{0};
    try {
        parallel_chunks(0, 10000, 1, 0, [&](int from, int, int) {
            ++ran;
            if (from == 3) throw std::runtime_error("chunk 3 failed");
            std::this_thread::sleep_for(std::chrono::microseconds(200));
        });
        ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "chunk 3 failed");
    }
    EXPECT_LT(ran.load(), 10000);
    // The pool is still there for the next call.
    std::atomic<int> after{0};
    parallel_for(0, 64, 0, [&](int from, int to) { after += to - from; }, 1);
    EXPECT_EQ(after.load(), 64);
}

TEST(Parallel, NestedCallsFinish) {
    std::atomic<long> total{0};
    parallel_chunks(0, 8, 1, 0, [&](int, int, int) {
        parallel_for(0, 1000, 0, [&](int from, int to) { total += to - from; }, 10);
    });
    EXPECT_EQ(total.load(), 8000);
}

TEST(Parallel, ConcurrentMattesWithDifferentThreadCountsEqualTheSerialOnes) {
    // Two files with different decoders behind them: the chunk decoder (ZIP) and OpenEXR's
    // reader (multichannel.exr's PIZ), several threads at once, each with its own count.
    const fs::path samples = kSamples;
    struct Case {
        CryptomatteFile file;
        std::string type;
        std::string list;
        FloatImage serial;
    };
    std::vector<Case> cases;
    cases.push_back({CryptomatteFile::open(samples / "cornellBox_CryptoWildcard.0001.exr"), "uCryptoWildcard",
                     "*Rect*, sphere_*", {}});
    cases.push_back({CryptomatteFile::open(samples / "multichannel.exr"), "crypto_object",
                     "/obj/instance1:instances:1*", {}});
    const auto matte = [](const Case& c, int threads) {
        const CryptomatteType& type = c.file.type(c.type);
        return compute_matte(c.file, type, MatteList::parse(c.list).resolve(type.manifest.get()), {}, std::nullopt,
                             threads);
    };
    for (Case& c : cases) {
        c.serial = matte(c, 1);
        ASSERT_GT(c.serial.sum(), 100.0) << c.type;
    }

    std::mutex mutex;
    std::vector<std::string> mismatches;
    std::vector<std::thread> callers;
    for (int t = 0; t < 6; ++t)
        callers.emplace_back([&, t] {
            for (int round = 0; round < 3; ++round) {
                const Case& c = cases[static_cast<std::size_t>((t + round) % 2)];
                const int threads = std::array<int, 4>{1, 2, 3, 0}[static_cast<std::size_t>(t % 4)];
                const FloatImage m = matte(c, threads);
                if (m.pixels != c.serial.pixels || m.window != c.serial.window) {
                    const std::lock_guard lock(mutex);
                    mismatches.push_back(c.type + " at " + std::to_string(threads) + " threads");
                }
            }
        });
    for (std::thread& t : callers) t.join();
    EXPECT_TRUE(mismatches.empty()) << mismatches.size() << " mattes differ, first: " << mismatches.front();
}
