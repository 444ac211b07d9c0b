// Internal: OpenEXRCore contexts, made one way. Core never prints: a read that fails falls
// back to OpenEXR's reader, which says what is wrong, and a write keeps Core's first message
// for its Error. A file has one read context, opened with it and shared by its readers (the
// chunk table, every chunk decoder): OpenEXRCore reads chunks from many threads at once.
#pragma once

#include <openexr.h>

#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

namespace cryptomatte {
class CryptomatteFile;
}

namespace cryptomatte::detail {

// The first message OpenEXRCore reported on a context.
struct CoreMessages {
    std::mutex mutex;
    std::string first;
    // A read context's bytes when it reads from memory: the context's user data is this
    // struct, which its read callback reads them through.
    const std::string* memory = nullptr;
};

// What every context of core starts from: silent, or keeping the first message in `messages`.
exr_context_initializer_t core_initializer(CoreMessages* messages = nullptr);

class CoreReadContext {
public:
    // The file at `path`, or `memory` (its bytes) when given. Null when OpenEXRCore cannot read
    // the header: OpenEXR's reader then reads it, or says why.
    static std::shared_ptr<const CoreReadContext> open(const std::filesystem::path& path,
                                                       std::shared_ptr<const std::string> memory = nullptr);
    ~CoreReadContext();
    CoreReadContext(const CoreReadContext&) = delete;
    CoreReadContext& operator=(const CoreReadContext&) = delete;

    exr_const_context_t get() const noexcept { return context_; }
    // Whether Core read the header without a complaint. It reads on past an attribute it cannot
    // parse (a wrong type, an unknown compression) and fills in defaults, where OpenEXR's
    // reader refuses the file and says why.
    bool header_clean() const noexcept { return header_clean_; }

private:
    CoreReadContext() = default;
    exr_context_t context_ = nullptr;
    bool header_clean_ = false;
    CoreMessages messages_;
    std::shared_ptr<const std::string> memory_;  // the bytes read from, kept alive
};

// The read context `file` was opened with (null when Core could not read it).
const std::shared_ptr<const CoreReadContext>& core_context(const CryptomatteFile& file) noexcept;

}  // namespace cryptomatte::detail
