// Rank-channel discovery: which channels of a file's headers hold the ranked ID/coverage pairs
// of a type (the RankLayout of file.h).
#pragma once

#include <cryptomatte/file.h>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cryptomatte {

// A channel as a header lists it, for discovery.
struct PartChannels {
    int part = 0;
    std::string part_name;  // empty for single-part files
    std::vector<std::pair<std::string, ChannelType>> channels;
};

// Finds `<type_name>NN.<suffix>` channels (suffix R/G/B/A or r/g/b/a, or red/green/blue/alpha
// in any case), also prefixed by the part's name in multi-part files. When the exact name has
// none, the names Nuke gives the layer when it writes the file again are tried (see
// nuke_layer_names), so a Blender `custom.crypto` read back as `custom_crypto00.red` is found.
// Layer i holds ranks 2i and 2i+1; the last layer may hold only rank 2i. Throws Error for a
// gap in the layer numbers (00 and 02 without 01), a layer missing an ID or coverage
// channel, or a non-float channel.
RankLayout find_rank_layout(const std::vector<PartChannels>& parts, std::string_view type_name,
                            const std::string& file);

// The layer names Nuke makes of a type name: every character outside A-Z a-z 0-9 _ - becomes
// '_' (per UTF-8 character, then per byte), and a leading digit gets a '_' in front. Empty when
// the name is already legal.
std::vector<std::string> nuke_layer_names(std::string_view name);

// Splits "a.b.c" at the last dot: {"a.b", "c"}; no dot gives {"", name}.
std::pair<std::string_view, std::string_view> split_layer_channel(std::string_view channel);

}  // namespace cryptomatte
