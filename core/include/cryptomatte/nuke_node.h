// Nuke's copy-paste text for one Cryptomatte gizmo (Psyop's, node class `Cryptomatte`), so a
// selection made here is pasted into Nuke's node graph as the node that keys it.
#pragma once

#include <string>
#include <string_view>

namespace cryptomatte {

// The node as Nuke writes it to the clipboard: pasted over a selected node it connects to it.
// Knobs from the gizmo's own file (nuke/Cryptomatte.gizmo): `cryptoLayer` (its stored layer
// selection), `cryptoLayerLock` (set, so the gizmo keeps that layer instead of switching to the
// input's first) and `matteList` (matte-list text, the grammar the gizmo reads,
// MatteList::format()). Values are quoted and escaped for Nuke's Tcl.
std::string nuke_cryptomatte_node(std::string_view layer, std::string_view matte_list);

// `text` as one Tcl word in double quotes: \ " [ ] $ { } escaped, so Nuke reads it back as is.
std::string nuke_quoted(std::string_view text);

}  // namespace cryptomatte
