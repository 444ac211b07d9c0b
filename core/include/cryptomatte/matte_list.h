// The matte list: the selection text a compositor types into the Nuke gizmo's knob,
// e.g.  bunny, "name, with comma", sphere_*, -sphere_2, <1.2e-5>
// The grammar is documented in docs/matte-list.md. Also the text Nuke pastes as the gizmo that
// keys a matte list.
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/id.h>
#include <cryptomatte/manifest.h>

#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

struct MatteEntry {
    enum class Kind {
        Name,     // a literal name
        Pattern,  // holds an unescaped *, ? or [set]
        Id,       // <float>
    };

    Kind kind = Kind::Name;
    bool exclude = false;  // written with a leading '-'
    // Name: the literal name. Pattern: the glob, with '\' escaping *?[]\ literally.
    // Id: the text between < and > as written, so formatting gives it back unchanged.
    std::string text;
    Id id = 0;  // Kind::Id only

    static MatteEntry name(std::string literal, bool exclude = false);
    static MatteEntry pattern(std::string glob, bool exclude = false);
    static MatteEntry raw_id(Id id, bool exclude = false);

    // The entry as the gizmo writes it: quoted when it holds an escape, a space, a
    // comma or a quote, starts with '-' or '<', or is the empty name.
    std::string format() const;

    friend bool operator==(const MatteEntry&, const MatteEntry&) = default;
};

// The codes of resolve()'s warnings: a pattern that matched no name, and a name that is not
// in the manifest (so its hash is selected, which may match no pixel).
inline constexpr const char* kMatchesNothing = "no-match";
inline constexpr const char* kNotInManifest = "not-in-manifest";

class MatteList {
public:
    MatteList() = default;
    explicit MatteList(std::vector<MatteEntry> entries) : entries_(std::move(entries)) {}

    // Throws Error("matte list: <reason> at column N") on an unterminated quote, text after a
    // closing quote, an empty entry, or a bad <float>; the Error names `where`, the file and
    // type the list is for, when given.
    static MatteList parse(std::string_view text, const Location& where = {});

    // Comma-and-space separated, the form the gizmo's knob holds.
    std::string format() const;

    const std::vector<MatteEntry>& entries() const noexcept { return entries_; }
    bool empty() const noexcept { return entries_.empty(); }

    // Inclusions, then exclusions removed. A list of only exclusions starts from every
    // name in the manifest. Names missing from the manifest are hashed, so a file
    // without a manifest still works; patterns match manifest names only. Names that
    // had to be hashed and patterns that matched nothing are reported in `warnings`, naming
    // `where` (the file and type of the manifest).
    IdSet resolve(const Manifest* manifest, Warnings* warnings = nullptr, const Location& where = {}) const;

    // Each pattern replaced by the manifest names it matches, in manifest order;
    // names and IDs kept. What the gizmo shows after "expand wildcards".
    MatteList expanded(const Manifest& manifest) const;

    // Picking, as the gizmo's eyedropper does it: the list afterwards selects exactly what
    // it selected before, plus (add_id) or minus (remove_id) `id`. A name and its <ID> are
    // one entry: removing drops whichever spelling selects the ID, adding lifts an exclusion
    // of it instead of writing a second spelling. Only an ID that a pattern (or a list of
    // only exclusions) still selects gets an exclusion of its own. Returns the entry that
    // names the ID (its manifest name, else <ID>), with `exclude` set when one was added.
    MatteEntry add_id(Id id, const Manifest* manifest);
    MatteEntry remove_id(Id id, const Manifest* manifest);
    // How picking writes an ID: its first manifest name, else <ID> as the gizmo prints it.
    static MatteEntry entry_for(Id id, const Manifest* manifest);

    // Appends an entry unless an equal one is there; removes every equal one. ID entries
    // compare by their bits, so 123.45f finds a typed <123.45>. Textual: see add_id for
    // what a pick does.
    void add(MatteEntry entry);
    bool remove(const MatteEntry& entry);

private:
    std::vector<MatteEntry> entries_;
};

// fnmatch-style, case-sensitive: '*' any run, '?' one UTF-8 character, '[set]' with
// ranges and '!'/'^' negation, '\x' the literal x. An unclosed '[' is literal.
bool wildcard_match(std::string_view glob, std::string_view name) noexcept;

// The glob that matches exactly `literal` (escapes * ? [ ] \).
std::string escape_wildcards(std::string_view literal);

// Nuke's copy-paste text for one Cryptomatte gizmo (Psyop's, node class `Cryptomatte`), so a
// selection made here is pasted into Nuke's node graph as the node that keys it.
//
// The node as Nuke writes it to the clipboard: pasted over a selected node it connects to it.
// Knobs from the gizmo's own file (nuke/Cryptomatte.gizmo): `cryptoLayer` (its stored layer
// selection), `cryptoLayerLock` (set, so the gizmo keeps that layer instead of switching to the
// input's first) and `matteList` (matte-list text, the grammar the gizmo reads,
// MatteList::format()). Values are quoted and escaped for Nuke's Tcl.
std::string nuke_cryptomatte_node(std::string_view layer, std::string_view matte_list);

// `text` as one Tcl word in double quotes: \ " [ ] $ { } escaped, so Nuke reads it back as is.
std::string nuke_quoted(std::string_view text);

}  // namespace cryptomatte
