#include "exr/core_context.h"

#include <cryptomatte/file.h>

#include "huge_pages.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace cryptomatte::detail {

namespace {

void keep_first_message(exr_const_context_t context, exr_result_t, const char* message) {
    void* user = nullptr;
    if (exr_get_user_data(context, &user) != EXR_ERR_SUCCESS || !user || !message) return;
    auto* messages = static_cast<CoreMessages*>(user);
    const std::lock_guard lock(messages->mutex);
    if (messages->first.empty()) messages->first = message;
}

int64_t read_memory(exr_const_context_t, void* user, void* buffer, uint64_t size, uint64_t offset,
                    exr_stream_error_func_ptr_t) {
    const auto& bytes = *static_cast<const CoreMessages*>(user)->memory;
    if (offset >= bytes.size()) return 0;
    const std::uint64_t n = std::min<std::uint64_t>(size, bytes.size() - offset);
    std::memcpy(buffer, bytes.data() + offset, n);
    return static_cast<int64_t>(n);
}

// Large blocks (the 50 MB manifest attribute of a million names) in huge pages: where page
// faults are dear, reading one into them costs a fault per 2 MB rather than per 4 KB.
void* core_alloc(size_t bytes) {
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    if (bytes < 4 * kHuge) return std::malloc(bytes);
    if (bytes > SIZE_MAX - kHuge) return nullptr;
    void* block = std::aligned_alloc(kHuge, (bytes + kHuge - 1) / kHuge * kHuge);
    if (block) advise_huge_pages(block, bytes);
    return block;
}

int64_t memory_size(exr_const_context_t, void* user) {
    return static_cast<int64_t>(static_cast<const CoreMessages*>(user)->memory->size());
}

}  // namespace

exr_context_initializer_t core_initializer(CoreMessages* messages) {
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.alloc_fn = core_alloc;
    init.free_fn = std::free;
    if (messages) {
        init.error_handler_fn = keep_first_message;
        init.user_data = messages;
    } else {
        init.error_handler_fn = [](exr_const_context_t, exr_result_t, const char*) {};
    }
    return init;
}

std::shared_ptr<const CoreReadContext> CoreReadContext::open(const std::filesystem::path& path,
                                                             std::shared_ptr<const std::string> memory) {
    std::shared_ptr<CoreReadContext> opened(new CoreReadContext);
    exr_context_initializer_t init = core_initializer(&opened->messages_);
    if (memory) {
        opened->memory_ = std::move(memory);
        opened->messages_.memory = opened->memory_.get();
        init.read_fn = read_memory;
        init.size_fn = memory_size;
    }
    if (exr_start_read(&opened->context_, path.c_str(), &init) != EXR_ERR_SUCCESS) return nullptr;
    const std::lock_guard lock(opened->messages_.mutex);
    opened->header_clean_ = opened->messages_.first.empty();
    return opened;
}

const std::shared_ptr<const CoreReadContext>& core_context(const CryptomatteFile& file) noexcept { return file.core_; }

CoreReadContext::~CoreReadContext() {
    if (context_) exr_finish(&context_);
}

}  // namespace cryptomatte::detail
