// What Decryptomatte's channels become when written: their ID sets and names for the matte
// functions, unique stems for channel and file names, and the metadata naming each channel.
// Shared by the node, extraction's outputs and diff.
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/image.h>
#include <cryptomatte/nodes/decryptomatte.h>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cryptomatte {

// The ID sets and channel names of `channels`, in order, as compute_mattes and stream_mattes take them.
std::vector<IdSet> decrypt_id_sets(const std::vector<DecryptChannel>& channels);
std::vector<std::string> decrypt_channel_names(const std::vector<DecryptChannel>& channels);

// A name with its stem: sanitised (sanitize_channel_name; "id_<hex>" for a <float> ID) and unique
// among the names given. When sanitising leaves no letter or digit, or two names would collide,
// the ID is appended ("_9623511e"). Decryptomatte's channel names and {name} in file names.
struct NamedStem {
    std::string name;
    Id id = 0;
    std::string stem;
};
// The stems of (name, ID) pairs, in order, each name once.
std::vector<NamedStem> unique_stems(const std::vector<std::pair<std::string, Id>>& named);

// The attribute naming a channel's name: "decryptomatte/channel/<channel>".
std::string decrypt_channel_attribute(std::string_view channel);

// The metadata Decryptomatte records for its channels.
void record_decrypt_metadata(FloatImage& image, std::string_view type,
                             const std::vector<DecryptChannel>& channels);

}  // namespace cryptomatte
