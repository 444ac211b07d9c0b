#include <cryptomatte/error.h>
#include <cryptomatte/matte_list.h>

#include "near_names.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>

namespace cryptomatte {

namespace {

bool needs_glob_escape(char c) noexcept {
    return c == '*' || c == '?' || c == '[' || c == ']' || c == '\\';
}

// What a backslash escapes in the list text: the glob characters and the quote.
bool is_escapable(char c) noexcept { return needs_glob_escape(c) || c == '"'; }

// The glob form of one character that was escaped in the text.
void append_escaped(std::string& glob, char c) {
    if (needs_glob_escape(c)) glob += '\\';
    glob += c;
}

// Drops escapes that change nothing (\x for an ordinary x), so equal patterns compare equal
// and format() can write the text as it is.
std::string canonical_glob(std::string_view glob) {
    std::string out;
    out.reserve(glob.size());
    for (std::size_t i = 0; i < glob.size(); ++i) {
        if (glob[i] != '\\') {
            out += glob[i];
        } else if (i + 1 < glob.size()) {
            append_escaped(out, glob[++i]);
        } else {
            out += "\\\\";  // the matcher reads a trailing '\' as itself
        }
    }
    return out;
}

// Picking compares IDs bit for bit, whatever decimal text an <ID> entry was written with.
bool same_entry(const MatteEntry& a, const MatteEntry& b) {
    if (a.kind == MatteEntry::Kind::Id && b.kind == MatteEntry::Kind::Id)
        return a.exclude == b.exclude && a.id == b.id;
    return a == b;
}


// An entry's text built both ways at once: it becomes a Pattern if any wildcard was left
// unescaped, a Name otherwise.
struct Body {
    std::string literal;
    std::string glob;
    bool wild = false;

    void add(char c) {
        literal += c;
        glob += c;
        wild = wild || c == '*' || c == '?' || c == '[';
    }
    void add_escaped(char c) {
        literal += c;
        append_escaped(glob, c);
    }
    void store(MatteEntry& e) {
        e.kind = wild ? MatteEntry::Kind::Pattern : MatteEntry::Kind::Name;
        e.text = wild ? std::move(glob) : std::move(literal);
    }
};

class Parser {
public:
    Parser(std::string_view text, const Location& where) : text_(text), where_(where) {}

    std::vector<MatteEntry> parse() {
        std::vector<MatteEntry> entries;
        skip_spaces();
        if (at_end()) return entries;  // a blank knob is an empty selection
        for (;;) {
            entries.push_back(entry());
            if (at_end()) return entries;
            ++pos_;  // the comma
            skip_spaces();
        }
    }

private:
    [[noreturn]] void fail(std::string_view what, std::size_t pos) const {
        throw Error(where_.file, where_.type, fmt::format("matte list: {} at column {}", what, pos + 1));
    }

    bool at_end() const noexcept { return pos_ == text_.size(); }
    char peek() const noexcept { return text_[pos_]; }

    void skip_spaces() noexcept {
        while (!at_end() && peek() == ' ') ++pos_;
    }

    // Parses from the current position (spaces skipped) up to the next top-level comma.
    MatteEntry entry() {
        const std::size_t start = pos_;
        MatteEntry e;
        if (!at_end() && peek() == '-') {
            e.exclude = true;
            ++pos_;
            skip_spaces();
        }
        if (at_end() || peek() == ',') fail("empty entry", start);
        if (peek() == '<') return id_entry(e);
        if (peek() == '"') {
            quoted(e);
        } else {
            unquoted(e);
        }
        return e;
    }

    MatteEntry id_entry(MatteEntry e) {
        const std::size_t start = pos_;
        std::size_t end = text_.find(',', pos_);
        if (end == std::string_view::npos) end = text_.size();
        pos_ = end;
        std::string_view written = text_.substr(start, end - start);
        while (!written.empty() && written.back() == ' ') written.remove_suffix(1);
        const auto id = written.size() >= 2 && written.back() == '>'
                            ? parse_float_id(written)
                            : std::nullopt;
        if (!id) fail(fmt::format("invalid ID {}", written), start);
        e.kind = MatteEntry::Kind::Id;
        e.text = std::string(written.substr(1, written.size() - 2));
        e.id = *id;
        return e;
    }

    void quoted(MatteEntry& e) {
        const std::size_t open = pos_++;
        Body body;
        for (;;) {
            if (at_end()) fail("unterminated quote", open);
            const char c = peek();
            if (c == '"') break;
            if (c == '\\') {
                body.add_escaped(escaped());
            } else {
                body.add(c);
                ++pos_;
            }
        }
        ++pos_;  // the closing quote
        skip_spaces();
        if (!at_end() && peek() != ',') fail("text after closing quote", pos_);
        body.store(e);
    }

    // Runs to the next comma; unescaped trailing spaces are dropped, as the gizmo quotes
    // every name that really ends in a space.
    void unquoted(MatteEntry& e) {
        Body body;
        // Lengths up to the last character that is not an unescaped space.
        std::size_t keep = 0;
        std::size_t keep_glob = 0;
        while (!at_end() && peek() != ',') {
            const char c = peek();
            if (c == '\\') {
                body.add_escaped(escaped());
            } else {
                body.add(c);
                ++pos_;
                if (c == ' ') continue;
            }
            keep = body.literal.size();
            keep_glob = body.glob.size();
        }
        body.literal.resize(keep);
        body.glob.resize(keep_glob);
        body.store(e);
    }

    // The character a backslash stands for. As in the gizmo, only \\ \" \* \? \[ \] are
    // escapes; before anything else (or at the end) the backslash is itself.
    char escaped() {
        if (pos_ + 1 < text_.size() && is_escapable(text_[pos_ + 1])) {
            pos_ += 2;
            return text_[pos_ - 1];
        }
        ++pos_;
        return '\\';
    }

    std::string_view text_;
    const Location& where_;
    std::size_t pos_ = 0;
};

struct Utf8Char {
    char32_t code;
    std::size_t size;  // in bytes
};

// The character starting at s[i]. A byte that does not start a valid sequence is one
// character of its own, mapped into the surrogate range (as Python's surrogateescape does)
// so it never equals a real character.
Utf8Char decode_utf8(std::string_view s, std::size_t i) noexcept {
    const auto lead = static_cast<unsigned char>(s[i]);
    const Utf8Char invalid{0xdc00u + lead, 1};
    std::size_t size;
    char32_t code;
    if (lead < 0x80) return {lead, 1};
    if ((lead & 0xe0) == 0xc0) {
        size = 2;
        code = lead & 0x1f;
    } else if ((lead & 0xf0) == 0xe0) {
        size = 3;
        code = lead & 0x0f;
    } else if ((lead & 0xf8) == 0xf0) {
        size = 4;
        code = lead & 0x07;
    } else {
        return invalid;
    }
    if (i + size > s.size()) return invalid;
    for (std::size_t k = 1; k < size; ++k) {
        const auto b = static_cast<unsigned char>(s[i + k]);
        if ((b & 0xc0) != 0x80) return invalid;
        code = code << 6 | (b & 0x3f);
    }
    return {code, size};
}

// One character of a [set], escapes resolved; advances g.
char32_t set_char(std::string_view glob, std::size_t& g) noexcept {
    if (glob[g] == '\\' && g + 1 < glob.size()) ++g;
    const Utf8Char c = decode_utf8(glob, g);
    g += c.size;
    return c.code;
}

enum class SetResult { Unclosed, Match, NoMatch };

// Matches the [set] starting at glob[g] against code point c; on a closed set, g moves past
// the closing ']'.
SetResult match_set(std::string_view glob, std::size_t& g, char32_t c) noexcept {
    std::size_t i = g + 1;
    const bool negate = i < glob.size() && (glob[i] == '!' || glob[i] == '^');
    if (negate) ++i;
    bool matched = false;
    bool first = true;  // a ']' first in the set is a member
    while (i < glob.size()) {
        if (glob[i] == ']' && !first) {
            g = i + 1;
            return matched != negate ? SetResult::Match : SetResult::NoMatch;
        }
        first = false;
        const char32_t lo = set_char(glob, i);
        if (i + 1 < glob.size() && glob[i] == '-' && glob[i + 1] != ']') {
            ++i;
            const char32_t hi = set_char(glob, i);
            matched = matched || (lo <= c && c <= hi);
        } else {
            matched = matched || c == lo;
        }
    }
    return SetResult::Unclosed;
}

}  // namespace

MatteEntry MatteEntry::name(std::string literal, bool exclude) {
    return MatteEntry{Kind::Name, exclude, std::move(literal), 0};
}

MatteEntry MatteEntry::pattern(std::string glob, bool exclude) {
    return MatteEntry{Kind::Pattern, exclude, canonical_glob(glob), 0};
}

MatteEntry MatteEntry::raw_id(Id id, bool exclude) {
    std::string text = format_float_id(id);
    return MatteEntry{Kind::Id, exclude, text.substr(1, text.size() - 2), id};
}

std::string MatteEntry::format() const {
    const std::string prefix = exclude ? "-" : "";
    if (kind == Kind::Id) return fmt::format("{}<{}>", prefix, text);

    const std::string glob = kind == Kind::Name ? escape_wildcards(text) : text;
    std::string body;
    body.reserve(glob.size());
    for (char c : glob) {
        if (c == '"') body += '\\';
        body += c;
    }
    // Quoted whenever the unquoted form would read back differently.
    const bool quote = body.empty() || body.front() == '-' || body.front() == '<' ||
                       body.find_first_of("\\ ,\"") != std::string::npos;
    return quote ? fmt::format("{}\"{}\"", prefix, body) : prefix + body;
}

MatteList MatteList::parse(std::string_view text, const Location& where) {
    return MatteList(Parser(text, where).parse());
}

std::string MatteList::format() const {
    std::string out;
    for (const MatteEntry& e : entries_) {
        if (!out.empty()) out += ", ";
        out += e.format();
    }
    return out;
}

namespace {

// Manifest names a person probably meant by `wanted`, which is not one: the same but for case,
// the name with its leading '/' or its namespace ("cube1" for "/cube1", "chair01:seat"), or a
// typo away. At most three, in manifest order.
std::vector<std::string> near_names(std::string_view wanted, const Manifest& manifest) {
    const auto lower = [](std::string_view text) {
        std::string out(text);
        for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return out;
    };
    const std::string wanted_lower = lower(wanted);
    std::vector<std::string> near;
    for (const ManifestEntry& m : manifest.entries()) {
        const std::string_view name = m.name;
        const std::size_t cut = name.find_last_of("/:");
        const std::string_view last = cut == std::string_view::npos ? name : name.substr(cut + 1);
        if (lower(name) == wanted_lower || last == wanted || a_typo_away(wanted, name))
            near.push_back(m.name);
        if (near.size() == 3) break;
    }
    return near;
}

// The IDs one entry selects (or, excluded, removes), reporting what it could not find.
void entry_ids(const MatteEntry& e, const Manifest* manifest, IdSet& out, Warnings* warnings,
               const Location& where) {
    const bool have_names = manifest && !manifest->empty();
    const bool unreadable = manifest && !manifest->unreadable_reason().empty();
    const auto warn = [&](std::string message, const char* code) {
        if (warnings) warnings->push_back({where.file, where.type, std::move(message), code});
    };
    switch (e.kind) {
        case MatteEntry::Kind::Id: out.insert(e.id); break;
        case MatteEntry::Kind::Name: {
            const auto found = manifest ? manifest->find(e.text) : std::nullopt;
            const Id id = found ? *found : id_from_name(e.text);
            out.insert(id);
            if (!found && (have_names || unreadable)) {
                const std::vector<std::string> near = have_names ? near_names(e.text, *manifest)
                                                                 : std::vector<std::string>{};
                warn(fmt::format("{} is not in the manifest{}; selecting its hash {}{}", e.format(),
                                 unreadable ? " (it could not be read)" : "", format_float_id(id),
                                 near.empty() ? "" : fmt::format("; did you mean {}?", or_list(near))),
                     kNotInManifest);
            }
            break;
        }
        case MatteEntry::Kind::Pattern: {
            bool matched = false;
            if (manifest)
                for (const ManifestEntry& m : manifest->entries())
                    if (wildcard_match(e.text, m.name)) {
                        out.insert(m.id);
                        matched = true;
                    }
            if (!matched)
                warn(fmt::format("{} matches no name{}", e.format(),
                                 have_names   ? " in the manifest"
                                 : unreadable ? " (the manifest could not be read)"
                                              : " (the type has no manifest)"),
                     kMatchesNothing);
            break;
        }
    }
}

bool selects(const MatteEntry& e, const Manifest* manifest, Id id) {
    IdSet ids;
    entry_ids(e, manifest, ids, nullptr, {});
    return ids.count(id) != 0;
}

bool has_inclusion(const std::vector<MatteEntry>& entries) {
    return std::any_of(entries.begin(), entries.end(), [](const MatteEntry& e) { return !e.exclude; });
}

}  // namespace

IdSet MatteList::resolve(const Manifest* manifest, Warnings* warnings, const Location& where) const {
    IdSet included;
    IdSet excluded;
    for (const MatteEntry& e : entries_)
        entry_ids(e, manifest, e.exclude ? excluded : included, warnings, where);
    // A list of only exclusions starts from every name, even when they exclude nothing.
    if (!entries_.empty() && !has_inclusion(entries_) && manifest)
        for (const ManifestEntry& m : manifest->entries()) included.insert(m.id);
    for (Id id : excluded) included.erase(id);
    return included;
}

MatteEntry MatteList::entry_for(Id id, const Manifest* manifest) {
    const auto names = manifest ? manifest->names_for(id) : std::vector<std::string_view>{};
    return names.empty() ? MatteEntry::raw_id(id) : MatteEntry::name(std::string(names.front()));
}

MatteEntry MatteList::add_id(Id id, const Manifest* manifest) {
    const MatteEntry spelling = entry_for(id, manifest);
    if (resolve(manifest).count(id)) return spelling;
    // A list of only exclusions starts from every name in the manifest.
    const bool from_every_name =
        !entries_.empty() && !has_inclusion(entries_) && manifest && !manifest->empty();

    // Lift the exclusions of this ID. An excluded pattern gives way to the names it matches
    // but this one, so that nothing else comes back with it.
    std::vector<MatteEntry> before = std::move(entries_);
    entries_.clear();
    for (MatteEntry& e : before) {
        if (!e.exclude || !selects(e, manifest, id)) {
            add(std::move(e));
        } else if (e.kind == MatteEntry::Kind::Pattern) {
            for (const ManifestEntry& m : manifest->entries())
                if (m.id != id && wildcard_match(e.text, m.name)) add(MatteEntry::name(m.name, true));
        }
    }
    if (resolve(manifest).count(id)) return spelling;

    // An inclusion ends "every name", so every name becomes an entry of its own first.
    if (from_every_name) entries_.insert(entries_.begin(), MatteEntry::pattern("*"));
    if (resolve(manifest).count(id)) return spelling;
    // A name the manifest gives another ID too would not select this one: use the ID.
    MatteEntry entry = selects(spelling, manifest, id) ? spelling : MatteEntry::raw_id(id);
    add(entry);
    return entry;
}

MatteEntry MatteList::remove_id(Id id, const Manifest* manifest) {
    MatteEntry spelling = entry_for(id, manifest);
    if (!resolve(manifest).count(id)) return spelling;
    const bool had_inclusion = has_inclusion(entries_);
    // Every inclusion that names exactly this ID goes, whichever way it is written.
    std::erase_if(entries_, [&](const MatteEntry& e) {
        return !e.exclude && e.kind != MatteEntry::Kind::Pattern && selects(e, manifest, id);
    });
    // Exclusions left without inclusions would start from every name: they trimmed only
    // what was just removed, so they go too.
    if (had_inclusion && !has_inclusion(entries_)) entries_.clear();
    if (!resolve(manifest).count(id)) return spelling;

    // Still selected through a pattern, or as one of every name: exclude it.
    if (!selects(spelling, manifest, id)) spelling = MatteEntry::raw_id(id);
    spelling.exclude = true;
    add(spelling);
    return spelling;
}

MatteList MatteList::expanded(const Manifest& manifest) const {
    MatteList out;
    for (const MatteEntry& e : entries_) {
        if (e.kind != MatteEntry::Kind::Pattern) {
            out.add(e);
            continue;
        }
        for (const ManifestEntry& m : manifest.entries())
            if (wildcard_match(e.text, m.name)) out.add(MatteEntry::name(m.name, e.exclude));
    }
    return out;
}

void MatteList::add(MatteEntry entry) {
    const auto same = [&entry](const MatteEntry& e) { return same_entry(e, entry); };
    if (std::none_of(entries_.begin(), entries_.end(), same)) entries_.push_back(std::move(entry));
}

bool MatteList::remove(const MatteEntry& entry) {
    const auto same = [&entry](const MatteEntry& e) { return same_entry(e, entry); };
    return std::erase_if(entries_, same) != 0;
}

// Greedy matching with a single restart point at the last '*': every other token consumes
// exactly one character, so retrying from the last star is enough and the cost stays
// O(glob * name) instead of exponential.
bool wildcard_match(std::string_view glob, std::string_view name) noexcept {
    constexpr std::size_t none = std::string_view::npos;
    std::size_t g = 0;
    std::size_t n = 0;
    std::size_t star_g = none;  // glob position just after the last '*'
    std::size_t star_n = 0;     // name position that star currently stops at

    while (n < name.size()) {
        if (g < glob.size()) {
            const char c = glob[g];
            if (c == '*') {
                star_g = ++g;
                star_n = n;
                continue;
            }
            if (c == '?') {
                ++g;
                n += decode_utf8(name, n).size;
                continue;
            }
            bool literal = true;
            if (c == '[') {
                const Utf8Char ch = decode_utf8(name, n);
                const SetResult r = match_set(glob, g, ch.code);
                if (r == SetResult::Match) {
                    n += ch.size;
                    continue;
                }
                literal = r == SetResult::Unclosed;
            }
            if (literal) {
                const std::size_t width = c == '\\' && g + 1 < glob.size() ? 2 : 1;
                if (glob[g + width - 1] == name[n]) {
                    g += width;
                    ++n;
                    continue;
                }
            }
        }
        if (star_g == none) return false;
        // Let the last star swallow one more character and retry from there.
        star_n += decode_utf8(name, star_n).size;
        g = star_g;
        n = star_n;
    }
    while (g < glob.size() && glob[g] == '*') ++g;
    return g == glob.size();
}

std::string escape_wildcards(std::string_view literal) {
    std::string out;
    out.reserve(literal.size());
    for (char c : literal) append_escaped(out, c);
    return out;
}

}  // namespace cryptomatte
