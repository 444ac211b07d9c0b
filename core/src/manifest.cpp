// Manifest parsing, indexing and sidecar loading. Parsing drives nlohmann's SAX parser
// straight into the entry list, indexed afterwards: no DOM for million-name manifests,
// file order is kept, and errors come with the byte position.
#include <cryptomatte/manifest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <memory>
#include <system_error>

namespace cryptomatte {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::uintmax_t kMaxSidecarBytes = std::uintmax_t(1) << 30;
// Names and values are user data of any length; messages show a readable prefix.
constexpr std::size_t kMaxShownBytes = 80;
constexpr std::size_t kMaxShownTokenBytes = 40;
constexpr std::string_view kSpace = " \t\r\n";

std::string_view trim(std::string_view text) {
    const std::size_t first = text.find_first_not_of(kSpace);
    if (first == std::string_view::npos) return {};
    return text.substr(first, text.find_last_not_of(kSpace) - first + 1);
}

std::size_t skip_space(std::string_view text, std::size_t i) {
    while (i < text.size() && kSpace.find(text[i]) != std::string_view::npos) ++i;
    return i;
}

bool is_utf8_continuation(char c) { return (static_cast<unsigned char>(c) & 0xc0) == 0x80; }

// A JSON string literal of `text` for messages, cut at a character boundary when long.
std::string as_literal(std::string_view text) {
    const bool cut = text.size() > kMaxShownBytes;
    if (cut) {
        std::size_t n = kMaxShownBytes;
        while (n > 0 && is_utf8_continuation(text[n])) --n;
        text = text.substr(0, n);
    }
    return json(text).dump(-1, ' ', false, json::error_handler_t::replace) + (cut ? "..." : "");
}

// nlohmann's message without its "[json.exception...] parse error at line, column: "
// prefix (we give our own position), and with the "last read" token shortened to its
// end, which can otherwise be an entire unterminated name.
std::string short_parse_reason(const std::string& what) {
    std::string reason = what;
    const std::size_t column = reason.find("column ");
    const std::size_t colon = reason.find(": ", column == std::string::npos ? 0 : column);
    if (colon != std::string::npos) reason.erase(0, colon + 2);

    constexpr std::string_view kLastRead = "; last read: '";
    const std::size_t start = reason.find(kLastRead);
    if (start == std::string::npos) return reason;
    const std::size_t token = start + kLastRead.size();
    std::size_t end = reason.rfind("'; expected ");
    if (end == std::string::npos || end < token) end = reason.size() - 1;
    if (end - token > kMaxShownTokenBytes) {
        std::size_t keep = end - kMaxShownTokenBytes;
        while (keep < end && is_utf8_continuation(reason[keep])) ++keep;
        reason.replace(token, keep - token, "...");
    }
    return reason;
}

// The name and ID indexes are open-addressing tables of 64-bit slots: the key (the
// name's hash, or the ID itself) in the high half, the entry's index + 1 in the low
// half, 0 when free. No allocation per name, unlike node maps, which on a million names
// cost more than the JSON parse. At most half full, so probe runs are short. The low
// half limits a manifest to 2^32 - 1 names; a 1 GiB sidecar holds at most 77 million.
constexpr std::uint64_t kFree = 0;

std::uint32_t slot_key(std::uint64_t slot) { return static_cast<std::uint32_t>(slot >> 32); }
std::size_t slot_entry(std::uint64_t slot) { return static_cast<std::uint32_t>(slot) - 1; }
std::uint64_t make_slot(std::uint32_t key, std::size_t entry) {
    return std::uint64_t(key) << 32 | (entry + 1);
}

// The slot with `key` whose entry passes `same`, or the free slot where it would go.
template <class Same>
std::size_t probe(const std::vector<std::uint64_t>& slots, std::uint32_t key, Same same) {
    const std::size_t mask = slots.size() - 1;
    // Fibonacci hashing spreads structured keys (small hand-made IDs) over the table.
    const int bits = std::countr_zero(slots.size());
    std::size_t i = (std::uint64_t(key) * 0x9e3779b97f4a7c15u) >> (64 - bits);
    while (slots[i] != kFree && !(slot_key(slots[i]) == key && same(slot_entry(slots[i]))))
        i = (i + 1) & mask;
    return i;
}

template <class Same>
std::optional<std::size_t> lookup(const std::vector<std::uint64_t>& slots, std::uint32_t key,
                                  Same same) {
    if (slots.empty()) return std::nullopt;
    const std::uint64_t slot = slots[probe(slots, key, same)];
    if (slot == kFree) return std::nullopt;
    return slot_entry(slot);
}

// Probes that match on the key alone (IDs are their own key), and probes that look for a
// free slot (re-inserting names, whose 32-bit hashes can coincide).
bool key_is_enough(std::size_t) { return true; }
bool free_only(std::size_t) { return false; }

void reserve_slots(std::vector<std::uint64_t>& slots, std::size_t count) {
    if (count * 2 <= slots.size()) return;
    std::vector<std::uint64_t> bigger(std::bit_ceil(std::max<std::size_t>(16, count * 2)), kFree);
    for (const std::uint64_t slot : slots)
        if (slot != kFree) bigger[probe(bigger, slot_key(slot), free_only)] = slot;
    slots.swap(bigger);
}

// The slot of `name`, or the free one for it, with room for one more name.
std::uint64_t& name_slot(std::vector<std::uint64_t>& by_name,
                         const std::vector<ManifestEntry>& entries, std::string_view name,
                         std::uint32_t hash) {
    reserve_slots(by_name, entries.size() + 1);
    return by_name[probe(by_name, hash, [&](std::size_t i) { return entries[i].name == name; })];
}

void index_id(std::vector<std::uint64_t>& by_id,
              std::unordered_map<Id, std::vector<std::size_t>>& collided, Id id,
              std::size_t entry) {
    reserve_slots(by_id, entry + 1);
    std::uint64_t& slot = by_id[probe(by_id, id, key_is_enough)];
    if (slot == kFree) slot = make_slot(id, entry);
    else collided[id].push_back(entry);
}

// Indexes the parsed names in one pass after parsing: consecutive probes overlap their
// cache misses, where a probe between two parser steps waits for memory (a fifth of the
// parse time on a million names). A repeated name gives its value to its first entry and
// is dropped, as JSON readers keep the last value.
void index_names(std::vector<ManifestEntry>& entries, std::vector<std::uint32_t>& hashes,
                 std::vector<std::uint64_t>& by_name, std::vector<std::string>& warnings) {
    reserve_slots(by_name, entries.size());
    std::vector<bool> repeated;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const auto same_name = [&](std::size_t j) { return entries[j].name == entries[i].name; };
        std::uint64_t& slot = by_name[probe(by_name, hashes[i], same_name)];
        if (slot == kFree) {
            slot = make_slot(hashes[i], i);
            continue;
        }
        ManifestEntry& first = entries[slot_entry(slot)];
        warnings.push_back(fmt::format(
            "manifest entry {} appears more than once; its later value {} replaces {}",
            as_literal(first.name), id_to_hex(entries[i].id), id_to_hex(first.id)));
        first.id = entries[i].id;
        repeated.resize(entries.size());
        repeated[i] = true;
    }
    if (repeated.empty()) return;

    std::size_t kept = 0;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        if (repeated[i]) continue;
        if (kept != i) {
            entries[kept] = std::move(entries[i]);
            hashes[kept] = hashes[i];
        }
        ++kept;
    }
    entries.resize(kept);
    std::fill(by_name.begin(), by_name.end(), kFree);
    for (std::size_t i = 0; i < kept; ++i)
        by_name[probe(by_name, hashes[i], free_only)] = make_slot(hashes[i], i);
}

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
                         const std::string& layer, Warnings* warnings) {
    std::vector<std::string> repairs;
    const auto finish = [&](ManifestSax& sax) {
        Manifest manifest;
        manifest.entries_ = std::move(sax.entries);
        manifest.exponent_fixed_ = sax.exponent_fixed;
        index_names(manifest.entries_, sax.hashes, manifest.by_name_, sax.warnings);
        if (warnings) {
            for (auto* list : {&repairs, &sax.warnings})
                for (std::string& message : *list)
                    warnings->push_back({file, layer, std::move(message)});
        }
        reserve_slots(manifest.by_id_, manifest.entries_.size());
        for (std::size_t i = 0; i < manifest.entries_.size(); ++i)
            index_id(manifest.by_id_, manifest.collided_, manifest.entries_[i].id, i);
        return manifest;
    };

    const std::string_view trimmed = trim(json_text);
    if (trimmed.empty()) throw Error(file, layer, "manifest is empty");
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
        if (!sax.syntax_error()) return Error(file, layer, sax.error);
        return Error(file, layer,
                     fmt::format("manifest is not valid JSON at {}: {}",
                                 position_text(json_text, *sax.error_byte), sax.error));
    };
    if (!uncomma) throw error_of(first);
    ManifestSax original;
    read_into(original, json_text);
    throw error_of(original);
}

void Manifest::add(std::string name, Id id) {
    const std::uint32_t hash = murmur3_32(name);
    std::uint64_t& slot = name_slot(by_name_, entries_, name, hash);
    if (slot != kFree) return;
    entries_.push_back({std::move(name), id});
    slot = make_slot(hash, entries_.size() - 1);
    index_id(by_id_, collided_, id, entries_.size() - 1);
}

std::optional<Id> Manifest::find(std::string_view name) const {
    const std::optional<std::size_t> entry = lookup(
        by_name_, murmur3_32(name), [&](std::size_t i) { return entries_[i].name == name; });
    if (!entry) return std::nullopt;
    return entries_[*entry].id;
}

bool Manifest::contains(Id id) const { return lookup(by_id_, id, key_is_enough).has_value(); }

std::vector<std::string_view> Manifest::names_for(Id id) const {
    std::vector<std::string_view> names;
    const std::optional<std::size_t> first = lookup(by_id_, id, key_is_enough);
    if (!first) return names;
    names.push_back(entries_[*first].name);
    if (const auto more = collided_.find(id); more != collided_.end())
        for (std::size_t i : more->second) names.push_back(entries_[i].name);
    return names;
}

std::vector<Collision> Manifest::collisions() const {
    std::vector<Collision> out;
    out.reserve(collided_.size());
    for (const auto& [id, more] : collided_) {
        const std::vector<std::string_view> names = names_for(id);
        out.push_back({id, {names.begin(), names.end()}});
    }
    std::sort(out.begin(), out.end(),
              [](const Collision& a, const Collision& b) { return a.id < b.id; });
    return out;
}

std::string Manifest::to_json() const {
    std::string out = "{";
    for (const ManifestEntry& entry : entries_) {
        if (out.size() > 1) out += ',';
        try {
            out += json(entry.name).dump();
        } catch (const json::type_error&) {
            throw Error(fmt::format("cannot write manifest: name {} is not valid UTF-8",
                                    as_literal(entry.name)));
        }
        out += ":\"";
        out += id_to_hex(entry.id);
        out += '"';
    }
    out += '}';
    return out;
}

Manifest Manifest::unreadable(std::string reason) {
    Manifest m;
    m.unreadable_ = std::move(reason);
    return m;
}

fs::path resolve_sidecar_path(const fs::path& exr_path, std::string_view manif_file,
                              const std::string& layer) {
    const std::string file = exr_path.string();
    const auto refuse = [&](std::string_view why) {
        return Error(file, layer, fmt::format("sidecar manifest path {} {}; refused",
                                              as_literal(manif_file), why));
    };
    if (manif_file.empty()) throw Error(file, layer, "sidecar manifest path is empty; refused");
    if (manif_file.find('\0') != std::string_view::npos) throw refuse("contains a NUL byte");

    // Windows writers use backslashes; read them as separators for the checks and the path.
    std::string relative(manif_file);
    std::replace(relative.begin(), relative.end(), '\\', '/');
    const bool drive = relative.size() >= 2 && relative[1] == ':' &&
                       ((relative[0] >= 'A' && relative[0] <= 'Z') ||
                        (relative[0] >= 'a' && relative[0] <= 'z'));
    if (relative.front() == '/' || drive) throw refuse("is absolute");
    for (std::size_t start = 0; start <= relative.size();) {
        const std::size_t end = std::min(relative.find('/', start), relative.size());
        if (std::string_view(relative).substr(start, end - start) == "..")
            throw refuse("leaves the image's folder");
        start = end + 1;
    }

    const fs::path folder = exr_path.has_parent_path() ? exr_path.parent_path() : fs::path(".");
    std::error_code ec;
    const fs::path real_folder = fs::weakly_canonical(folder, ec);
    if (ec) throw Error(file, layer, "cannot resolve the image's folder: " + ec.message());
    const fs::path target = fs::weakly_canonical(folder / relative, ec);
    if (ec) throw refuse("cannot be resolved (" + ec.message() + ")");
    // A symlink on the way can still lead out; compare the real locations.
    const fs::path inside = target.lexically_relative(real_folder);
    if (inside.empty() || *inside.begin() == "..")
        throw refuse("leads out of the image's folder through a symlink");
    return target;
}

Manifest load_sidecar_manifest(const fs::path& sidecar, const std::string& layer,
                               Warnings* warnings) {
    const std::string file = sidecar.string();
    const auto fail = [&](const std::string& reason) { return Error(file, layer, reason); };
    const auto os_error = [&](int code) {
        return fail("cannot read sidecar manifest: " + std::generic_category().message(code));
    };

    std::error_code ec;
    const fs::file_status status = fs::status(sidecar, ec);
    if (ec) throw fail("cannot read sidecar manifest: " + ec.message());
    if (fs::is_directory(status)) throw fail("sidecar manifest is a directory, not a file");
    // A FIFO or device could block or never end.
    if (!fs::is_regular_file(status)) throw fail("sidecar manifest is not a regular file");
    const std::uintmax_t size = fs::file_size(sidecar, ec);
    if (ec) throw fail("cannot read sidecar manifest: " + ec.message());
    if (size > kMaxSidecarBytes)
        throw fail(fmt::format("sidecar manifest is {} bytes, over the 1 GiB limit; refused",
                               size));

    const std::unique_ptr<std::FILE, int (*)(std::FILE*)> in(std::fopen(file.c_str(), "rb"),
                                                             &std::fclose);
    if (!in) throw os_error(errno);
    // Not zero-filled first, which would touch every page of a large sidecar twice.
    const auto text = std::make_unique_for_overwrite<char[]>(static_cast<std::size_t>(size));
    // A file that shrank meanwhile gives fewer bytes; one that grew is read up to `size`.
    const std::size_t read = std::fread(text.get(), 1, static_cast<std::size_t>(size), in.get());
    if (std::ferror(in.get())) throw os_error(errno);
    return Manifest::parse(std::string_view(text.get(), read), file, layer, warnings);
}

}  // namespace cryptomatte
