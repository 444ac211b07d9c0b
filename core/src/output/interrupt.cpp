#include <cryptomatte/image_io.h>

#include "output/atomic_write.h"

#include <atomic>
#include <csignal>
#include <cstring>
#include <string>
#include <unistd.h>

namespace cryptomatte {

namespace {

// The temporaries named lately, in a fixed table the signal handler can read without locks or
// allocation. A finished temporary has been renamed or removed, so unlinking its name again
// does nothing; the table only needs to hold the ones in flight, a few per thread.
constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;
enum SlotState : int { kSlotFree = 0, kSlotWriting = 1, kSlotNamed = 2 };

struct OutputSlot {
    std::atomic<int> state{kSlotFree};
    char path[kPathBytes] = {};
};

OutputSlot slots[kSlots];
std::atomic<unsigned> next_slot{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads slot states");

extern "C" void remove_and_reraise(int signal) {
    for (OutputSlot& slot : slots)
        if (slot.state.load(std::memory_order_acquire) == kSlotNamed) ::unlink(slot.path);
    struct sigaction fallback {};
    fallback.sa_handler = SIG_DFL;
    sigemptyset(&fallback.sa_mask);
    ::sigaction(signal, &fallback, nullptr);
    ::raise(signal);
}

}  // namespace

namespace detail {

void note_temporary(const std::filesystem::path& temporary) noexcept {
    const std::string& text = temporary.native();
    if (text.size() >= kPathBytes) return;  // longer than any path the system takes
    for (int attempt = 0; attempt < kSlots; ++attempt) {
        OutputSlot& slot = slots[next_slot.fetch_add(1, std::memory_order_relaxed) % kSlots];
        int state = slot.state.load(std::memory_order_relaxed);
        if (state == kSlotWriting || !slot.state.compare_exchange_strong(state, kSlotWriting, std::memory_order_acquire))
            continue;  // another thread is naming it
        std::memcpy(slot.path, text.c_str(), text.size() + 1);
        slot.state.store(kSlotNamed, std::memory_order_release);
        return;
    }
}

}  // namespace detail

void remove_unfinished_outputs_on_signals() {
    struct sigaction action {};
    action.sa_handler = remove_and_reraise;
    sigemptyset(&action.sa_mask);
    for (int signal : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(signal, &action, nullptr);
}

}  // namespace cryptomatte
