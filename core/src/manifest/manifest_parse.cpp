// Manifest parsing: nlohmann's SAX parser straight into the entry list, indexed afterwards:
// no DOM for million-name manifests, file order is kept, and errors come with the byte
// position. The repairs of the breakages seen in the field (docs/manifest.md) live here too.
#include <cryptomatte/manifest.h>

#include "manifest/manifest_index.h"
#include "manifest/manifest_text.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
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

void read_into(ManifestSax& sax, std::string_view text) {
    // Growing a million entries reallocates and copies many times; an entry has four
    // quotes and at least 14 bytes (`"":"00000000",`), which bounds a reservation.
    const std::size_t quotes = static_cast<std::size_t>(std::count(text.begin(), text.end(), '"'));
    const std::size_t estimate = std::min(quotes / 4, text.size() / 14);
    sax.entries.reserve(estimate);
    sax.hashes.reserve(estimate);
    json::sax_parse(text.begin(), text.end(), &sax);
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
                         const std::string& type, Warnings* warnings) {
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
