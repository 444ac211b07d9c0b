// Internal: every output goes to a hidden temporary sibling first and is renamed into place,
// so a failure never leaves a half-written file under the name a person asked for.
#pragma once

#include <cryptomatte/error.h>

#include <fmt/format.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>
#include <unistd.h>

namespace cryptomatte::detail {

// Writes `text` to `path` (a temporary: a sidecar manifest); Error naming it when that fails.
inline void write_text(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error(path.string(), {}, "cannot write the file");
}

// Remembers a temporary for remove_unfinished_outputs_on_signals() (interrupt.h).
void note_temporary(const std::filesystem::path& temporary) noexcept;

// A hidden sibling with the same extension, so writers that pick the format by extension
// (OpenImageIO) still pick the right one. Unique per process and call; an interrupted process
// removes it (interrupt.h).
inline std::filesystem::path temporary_sibling(const std::filesystem::path& target) {
    static std::atomic<unsigned> counter{0};
    // A stem cut short keeps the name within the 255 bytes file systems hold, where the target fits.
    const std::string stem = target.stem().string().substr(0, 200);
    const std::filesystem::path name =
        fmt::format(".{}.tmp{}-{}{}", stem, ::getpid(), counter++, target.extension().string());
    std::filesystem::path temporary = target.parent_path() / name;
    note_temporary(temporary);
    return temporary;
}

// `text` (a writer library's message) with the temporary's name replaced by the target's:
// the temporary is an implementation detail nobody asked for.
inline std::string hide_temporary(std::string text, const std::filesystem::path& temporary,
                                  const std::filesystem::path& target) {
    const std::pair<std::string, std::string> names[] = {
        {temporary.string(), target.string()},
        {temporary.filename().string(), target.filename().string()}};
    for (const auto& [from, to] : names)
        for (auto at = text.find(from); !from.empty() && at != std::string::npos;
             at = text.find(from, at + to.size()))
            text.replace(at, from.size(), to);
    return text;
}

// One output being written, the one way every writer commits: a hidden temporary sibling
// (registered for interrupts) that commit() renames onto the target, removed when the output is
// dropped uncommitted. A failure while writing becomes an Error that names the target, with the
// temporary's name hidden and the code and hint of the error kept.
class AtomicOutput {
public:
    explicit AtomicOutput(std::filesystem::path target)
        : target_(std::move(target)), temporary_(temporary_sibling(target_)) {}
    ~AtomicOutput() { discard(); }
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    const std::filesystem::path& target() const noexcept { return target_; }
    const std::filesystem::path& temporary() const noexcept { return temporary_; }
    bool committed() const noexcept { return committed_; }

    // Renames the temporary onto the target; Error "cannot write: REASON" naming the target.
    void commit() {
        std::error_code ec;
        std::filesystem::rename(temporary_, target_, ec);
        if (ec) {
            discard();
            throw Error(target_.string(), {}, fmt::format("cannot write: {}", ec.message()));
        }
        committed_ = true;
    }
    // Removes the temporary (nothing once committed).
    void discard() noexcept {
        if (committed_) return;
        std::error_code ec;
        std::filesystem::remove(temporary_, ec);
    }

    // The Error to throw for `e`, raised while writing the temporary.
    Error failure(const Error& e) const {
        return Error(target_.string(), e.type(), hide_temporary(e.reason(), temporary_, target_), e.code(), e.hint());
    }
    Error failure(const std::exception& e) const {
        return Error(target_.string(), {}, hide_temporary(fmt::format("cannot write: {}", e.what()), temporary_, target_));
    }

    // Runs write(temporary) and commits; on any failure the temporary goes and failure() is thrown.
    template <typename Write>
    void write(Write&& write) {
        try {
            write(temporary_);
        } catch (const Error& e) {
            discard();
            throw failure(e);
        } catch (const std::exception& e) {
            discard();
            throw failure(e);
        }
        commit();
    }

private:
    std::filesystem::path target_;
    std::filesystem::path temporary_;
    bool committed_ = false;
};

// Outputs written together, sidecar manifests and then their EXR: each a temporary until every
// one is whole, then renamed in the order added, so the EXR (added last) never names a sidecar
// that is not there yet. A failure is an Error naming the output it was writing (the last one
// when none is named), with every temporary's name hidden; every temporary is removed.
class OutputGroup {
public:
    AtomicOutput& add(std::filesystem::path target) {
        outputs_.push_back(std::make_unique<AtomicOutput>(std::move(target)));
        return *outputs_.back();
    }
    const std::filesystem::path& temporary(std::size_t i) const { return outputs_.at(i)->temporary(); }

    // Runs write() (which writes every temporary) and commits them all.
    template <typename Write>
    void write(Write&& write) {
        try {
            write();
        } catch (const Error& e) {
            throw failure(e, e.file());
        } catch (const std::exception& e) {
            throw failure(e, {});
        }
        for (const auto& o : outputs_) o->commit();
    }

private:
    template <typename E>
    Error failure(const E& e, const std::string& file) const {
        const AtomicOutput* named = outputs_.back().get();
        bool ours = file.empty();
        for (const auto& o : outputs_)
            if (file == o->temporary().string() || file == o->target().string()) {
                named = o.get();
                ours = true;
            }
        if constexpr (std::is_base_of_v<Error, E>)
            if (!ours) return e;  // an input that failed to read: its own name says what failed
        Error error = named->failure(e);
        for (const auto& o : outputs_) error = error.with_reason(hide_temporary(error.reason(), o->temporary(), o->target()));
        return error;
    }

    std::vector<std::unique_ptr<AtomicOutput>> outputs_;
};

}  // namespace cryptomatte::detail
