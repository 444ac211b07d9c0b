// Manifest parsing: nlohmann's SAX parser straight into the entry list, indexed afterwards:
// no DOM for million-name manifests, file order is kept, and errors come with the byte
// position. The repairs of the breakages seen in the field (docs/manifest.md) live here too.
#include <cryptomatte/manifest.h>

#include "accelerator_log.h"
#include "huge_pages.h"
#include "manifest/manifest_index.h"
#include "manifest/manifest_text.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cryptomatte/parallel.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <optional>

namespace cryptomatte {

using nlohmann::json;
using namespace detail;

namespace {

// Collects the entries of one parse attempt, or what made it fail.
class ManifestSax final : public nlohmann::json_sax<json> {
public:
    std::vector<ManifestEntry> entries;
    // Of the names, taken while each is still in cache.
    std::vector<std::uint32_t> hashes;
    std::size_t exponent_fixed = 0;  // hex values that were raw hashes
    std::vector<std::string> warnings;
    // Set when the input is not JSON: the 0-based byte offset and nlohmann's reason.
    std::optional<std::size_t> error_byte;
    std::string error;

    bool ok() const { return error.empty(); }
    bool syntax_error() const { return error_byte.has_value(); }

    bool null() override { return scalar("null", "null"); }
    bool boolean(bool value) override { return scalar(value ? "true" : "false", "a boolean"); }
    bool number_integer(number_integer_t value) override {
        return scalar(std::to_string(value), "a number");
    }
    bool number_unsigned(number_unsigned_t value) override {
        return scalar(std::to_string(value), "a number");
    }
    bool number_float(number_float_t, const string_t& text) override {
        return scalar(text, "a number");
    }
    bool binary(binary_t&) override { return scalar("binary data", "binary data"); }

    bool string(string_t& value) override {
        if (depth_ != 1) return scalar({}, "a string");
        const std::optional<std::uint32_t> hex = parse_hex32(value);
        if (!hex) return scalar(as_literal(value), "a string");
        const Id fixed = apply_exponent_fix(*hex);
        if (fixed != *hex) ++exponent_fixed;
        entries.push_back({key_, fixed});
        hashes.push_back(murmur3_32(key_));
        return true;
    }

    bool start_object(std::size_t) override {
        if (depth_ == 1) skip("{...}");
        ++depth_;
        return true;
    }
    bool end_object() override {
        --depth_;
        return true;
    }
    bool start_array(std::size_t) override {
        if (depth_ == 0) return not_an_object("an array");
        if (depth_ == 1) skip("[...]");
        ++depth_;
        return true;
    }
    bool end_array() override {
        --depth_;
        return true;
    }
    bool key(string_t& name) override {
        // Swapping keeps both buffers' capacity: no allocation per key.
        if (depth_ == 1) key_.swap(name);
        return true;
    }

    bool parse_error(std::size_t position, const std::string&,
                     const nlohmann::detail::exception& ex) override {
        // nlohmann counts the failing character as read, so its offset is one less.
        error_byte = position > 0 ? position - 1 : 0;
        error = short_parse_reason(ex.what());
        return false;
    }

private:
    std::size_t depth_ = 0;
    std::string key_;

    bool scalar(const std::string& shown, const char* kind) {
        if (depth_ == 0) return not_an_object(kind);
        if (depth_ == 1) skip(shown);
        return true;
    }
    void skip(const std::string& shown) {
        warnings.push_back(fmt::format("manifest entry {}: value {} is not 8 hex digits; skipped",
                                       as_literal(key_), shown));
    }
    bool not_an_object(const char* kind) {
        error = fmt::format("manifest must be a JSON object of names to 8 hex digits, not {}",
                            kind);
        return false;
    }
};

// The characters of `open`, `body` and `close` in turn: a piece of a manifest read as an
// object of its own, braces added without copying the piece.
class PieceIterator {
public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = char;
    using difference_type = std::ptrdiff_t;
    using pointer = const char*;
    using reference = const char&;

    PieceIterator() = default;
    PieceIterator(const std::array<std::string_view, 3>* parts, std::size_t part) : parts_(parts), part_(part) {
        enter();
    }
    const char& operator*() const { return *at_; }
    PieceIterator& operator++() {
        if (++at_ == end_) {
            ++part_;
            enter();
        }
        return *this;
    }
    PieceIterator operator++(int) {
        PieceIterator before = *this;
        ++*this;
        return before;
    }
    bool operator==(const PieceIterator& other) const { return at_ == other.at_ && part_ == other.part_; }
    bool operator!=(const PieceIterator& other) const { return !(*this == other); }

private:
    // Onto the first character of this part or a later one; past the last, the end.
    void enter() {
        while (part_ < 3 && (*parts_)[part_].empty()) ++part_;
        at_ = part_ < 3 ? (*parts_)[part_].data() : nullptr;
        end_ = part_ < 3 ? at_ + (*parts_)[part_].size() : nullptr;
    }
    const std::array<std::string_view, 3>* parts_ = nullptr;
    std::size_t part_ = 3;
    const char* at_ = nullptr;
    const char* end_ = nullptr;
};

void read_into(ManifestSax& sax, std::string_view open, std::string_view body, std::string_view close) {
    // Growing a million entries reallocates and copies many times; an entry has four
    // quotes and at least 14 bytes (`"":"00000000",`), which bounds a reservation.
    const std::size_t quotes = static_cast<std::size_t>(std::count(body.begin(), body.end(), '"'));
    const std::size_t estimate = std::min(quotes / 4, body.size() / 14);
    reserve_huge(sax.entries, estimate);
    reserve_huge(sax.hashes, estimate);
    if (open.empty() && close.empty()) {
        json::sax_parse(body.begin(), body.end(), &sax);
        return;
    }
    const std::array<std::string_view, 3> parts{open, body, close};
    json::sax_parse(PieceIterator(&parts, 0), PieceIterator(&parts, 3), &sax);
}

void read_into(ManifestSax& sax, std::string_view text) { read_into(sax, {}, text, {}); }

// Where a piece may end near `from`: just after a quote that no backslash escapes, followed by
// a comma and the next opening quote (`"<,>"`), or npos. Whether that quote closes a string is
// for the pieces' parse to prove.
std::size_t cut_near(std::string_view text, std::size_t from) {
    for (std::size_t at = text.find("\",", from); at != std::string_view::npos; at = text.find("\",", at + 1)) {
        if (at - from > (std::size_t(1) << 16)) break;  // no entry boundary near: not a manifest of entries
        std::size_t backslashes = 0;
        while (backslashes < at && text[at - 1 - backslashes] == '\\') ++backslashes;
        if (backslashes % 2 == 1) continue;
        if (const std::size_t next = skip_space(text, at + 2); next < text.size() && text[next] == '"') return at + 1;
    }
    return std::string_view::npos;
}

// A large manifest parses in pieces on several threads: cut after a value's closing quote and
// before the comma that follows, near each 1/k of the text. Each piece parses as an object of
// its own. All of them parsing proves each cut lay between two entries of the top-level
// object: a cut inside a string or a nested value leaves a piece unbalanced. Null when the
// text is small (no report: threads do not pay under a few MB), or when the pieces decline:
// the whole text is then parsed in one go, which says what is wrong with it.
constexpr std::size_t kPieceBytes = std::size_t(1) << 22;

std::optional<ManifestSax> read_in_pieces(std::string_view text, int threads, const std::string& file) {
    if (text.size() < 2 * kPieceBytes) return std::nullopt;
    const std::size_t workers = static_cast<std::size_t>(thread_count(threads));
    if (workers < 2) {
        report_accelerator(kManifestPieces, file, "one-thread", "one thread was given: parsed whole");
        return std::nullopt;
    }
    const std::size_t wanted = std::min(workers, text.size() / kPieceBytes);
    std::vector<std::size_t> cuts{0};  // piece k is [cuts[k], cuts[k + 1]), its comma skipped
    for (std::size_t k = 1; k < wanted; ++k) {
        const std::size_t cut = cut_near(text, std::max(cuts.back() + 1, text.size() / wanted * k));
        if (cut == std::string_view::npos) break;
        cuts.push_back(cut);
    }
    if (cuts.size() < 2) {
        report_accelerator(kManifestPieces, file, "no-entry-boundary",
                           fmt::format("no '\",\"' between two entries within 64 KB of byte {}: parsed whole",
                                       text.size() / wanted));
        return std::nullopt;
    }
    cuts.push_back(text.size());
    const auto pieces = static_cast<int>(cuts.size() - 1);
    std::vector<ManifestSax> parsed(static_cast<std::size_t>(pieces));
    parallel_chunks(0, pieces, 1, threads, [&](int from, int to, int) {
        for (int k = from; k < to; ++k) {
            // Every piece after the first starts at its cut's comma, which is skipped.
            const std::size_t begin = cuts[k] + (k > 0 ? 1 : 0);
            read_into(parsed[k], k > 0 ? "{" : "", text.substr(begin, cuts[k + 1] - begin), k + 1 < pieces ? "}" : "");
        }
    });
    std::size_t total = 0;
    for (std::size_t k = 0; k < parsed.size(); ++k) {
        if (!parsed[k].ok()) {
            report_accelerator(kManifestPieces, file, "piece-unparsed",
                               fmt::format("piece {} of {} (bytes {} to {}) did not parse alone: parsed whole", k + 1,
                                           pieces, cuts[k], cuts[k + 1]));
            return std::nullopt;
        }
        total += parsed[k].entries.size();
    }
    ManifestSax whole = std::move(parsed.front());
    const auto moved = [total](auto& items) {
        std::remove_reference_t<decltype(items)> joined;
        reserve_huge(joined, total);
        joined.insert(joined.end(), std::make_move_iterator(items.begin()), std::make_move_iterator(items.end()));
        items.swap(joined);
    };
    moved(whole.entries);
    moved(whole.hashes);
    for (std::size_t k = 1; k < parsed.size(); ++k) {
        ManifestSax& piece = parsed[k];
        whole.entries.insert(whole.entries.end(), std::make_move_iterator(piece.entries.begin()),
                             std::make_move_iterator(piece.entries.end()));
        whole.hashes.insert(whole.hashes.end(), piece.hashes.begin(), piece.hashes.end());
        whole.exponent_fixed += piece.exponent_fixed;
        whole.warnings.insert(whole.warnings.end(), std::make_move_iterator(piece.warnings.begin()),
                              std::make_move_iterator(piece.warnings.end()));
    }
    report_accelerator(kManifestPieces, file, {}, fmt::format("{} pieces", pieces));
    return whole;
}

std::string position_text(std::string_view text, std::size_t byte) {
    const std::string_view before = text.substr(0, byte);
    const std::size_t line = 1 + std::count(before.begin(), before.end(), '\n');
    const std::size_t line_start = before.rfind('\n');
    const std::size_t column = byte - (line_start == std::string_view::npos ? 0 : line_start + 1);
    return fmt::format("byte {} (line {}, column {})", byte, line, column + 1);
}

// Arnold at its entry cap: a `,` then (maybe) whitespace, then the closing `}`.
std::optional<std::string> without_trailing_comma(std::string_view text) {
    const std::size_t close = text.find_last_not_of(kSpace);
    if (close == std::string_view::npos || close == 0 || text[close] != '}') return std::nullopt;
    const std::size_t comma = text.find_last_not_of(kSpace, close - 1);
    if (comma == std::string_view::npos || text[comma] != ',') return std::nullopt;
    std::string out(text);
    out.erase(comma, 1);
    return out;
}

// When the quote at `text[i]` closes a key, the offset just past the entry's
// `":"<8 hex>"` and the `,` or `}` after it (whitespace allowed between); else npos.
std::size_t entry_end(std::string_view text, std::size_t i) {
    constexpr auto npos = std::string_view::npos;
    i = skip_space(text, i + 1);
    if (i >= text.size() || text[i] != ':') return npos;
    i = skip_space(text, i + 1);
    if (text.size() - i < 10 || text[i] != '"' || text[i + 9] != '"') return npos;
    if (!parse_hex32(text.substr(i + 1, 8))) return npos;
    i = skip_space(text, i + 10);
    if (i >= text.size() || (text[i] != ',' && text[i] != '}')) return npos;
    return i + 1;
}

struct QuoteRepair {
    std::string text;
    std::size_t names = 0;
    std::string first;  // as written, for the warning
};

// Writers that do not escape `"` in names: a key runs up to the first quote that
// starts a `":"<8 hex>"` entry ending; the quotes before it get escaped. One pass: each
// byte is looked at a bounded number of times, so hostile input cannot make it slow.
std::optional<QuoteRepair> escape_quotes_in_names(std::string_view text) {
    QuoteRepair repair;
    std::size_t i = skip_space(text, 0);
    if (i >= text.size() || text[i] != '{') return std::nullopt;
    i = skip_space(text, i + 1);
    repair.text.reserve(text.size() + 64);
    repair.text.append(text.substr(0, i));
    while (true) {
        if (i >= text.size() || text[i] != '"') return std::nullopt;
        const std::size_t name_start = ++i;
        repair.text += '"';
        bool escaped = false;
        std::size_t end = std::string_view::npos;
        while (true) {
            if (i >= text.size()) return std::nullopt;
            if (text[i] == '"') {
                if ((end = entry_end(text, i)) != std::string_view::npos) break;
                repair.text += "\\\"";
                escaped = true;
                ++i;
            } else if (text[i] == '\\') {
                if (i + 1 >= text.size()) return std::nullopt;
                repair.text.append(text.substr(i, 2));
                i += 2;
            } else {
                repair.text += text[i++];
            }
        }
        if (escaped && repair.names++ == 0) repair.first = text.substr(name_start, i - name_start);
        repair.text.append(text.substr(i, end - i));
        const bool last = text[end - 1] == '}';
        i = skip_space(text, end);
        repair.text.append(text.substr(end, i - end));
        if (last) break;
    }
    if (i != text.size() || repair.names == 0) return std::nullopt;
    return repair;
}

}  // namespace

Manifest Manifest::parse(std::string_view json_text, const std::string& file,
                         const std::string& type, Warnings* warnings, int threads) {
    std::vector<std::string> repairs;
    const auto finish = [&](ManifestSax& sax) {
        Manifest manifest;
        manifest.entries_ = std::move(sax.entries);
        manifest.exponent_fixed_ = sax.exponent_fixed;
        index_names(manifest.entries_, sax.hashes, manifest.by_name_, sax.warnings);
        if (warnings) {
            for (auto* list : {&repairs, &sax.warnings})
                for (std::string& message : *list)
                    warnings->push_back({file, type, std::move(message)});
        }
        reserve_slots(manifest.by_id_, manifest.entries_.size());
        for (std::size_t i = 0; i < manifest.entries_.size(); ++i)
            index_id(manifest.by_id_, manifest.collided_, manifest.entries_[i].id, i);
        return manifest;
    };

    const std::string_view trimmed = trim(json_text);
    if (trimmed.empty()) throw Error(file, type, "manifest is empty");
    if (trimmed == "}") {
        repairs.push_back("manifest is a lone \"}\", as Cycles writes for an empty manifest; "
                          "read as an empty manifest");
        ManifestSax none;
        return finish(none);
    }

    // A trailing `,}` is never valid JSON, so it is removed before the first parse, which
    // saves a whole failed parse of a large Arnold manifest.
    const std::optional<std::string> uncomma = without_trailing_comma(json_text);
    if (uncomma)
        repairs.push_back("manifest has a trailing comma before its closing \"}\", as Arnold "
                          "writes when it stops at its 100,000-name cap, so names may be "
                          "missing; removed the comma");
    const std::string_view candidate = uncomma ? std::string_view(*uncomma) : json_text;
    if (std::optional<ManifestSax> pieces = read_in_pieces(candidate, threads, file)) return finish(*pieces);
    ManifestSax first;
    read_into(first, candidate);
    if (first.ok()) return finish(first);
    // Each repair costs one more linear parse at most.
    if (const std::optional<QuoteRepair> requoted = escape_quotes_in_names(candidate)) {
        ManifestSax sax;
        read_into(sax, requoted->text);
        if (sax.ok()) {
            repairs.push_back(fmt::format(
                "manifest has unescaped double quotes in {} name{} (first: {}); escaped them",
                requoted->names, requoted->names == 1 ? "" : "s", as_literal(requoted->first)));
            return finish(sax);
        }
    }

    // Report what is wrong with the text as given, not with a repair of it.
    const auto error_of = [&](const ManifestSax& sax) {
        if (!sax.syntax_error()) return Error(file, type, sax.error);
        return Error(file, type,
                     fmt::format("manifest is not valid JSON at {}: {}",
                                 position_text(json_text, *sax.error_byte), sax.error));
    };
    if (!uncomma) throw error_of(first);
    ManifestSax original;
    read_into(original, json_text);
    throw error_of(original);
}

}  // namespace cryptomatte
