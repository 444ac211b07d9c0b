// Decryptomatte: one matte channel per selected name, or per every name, in one pass.
// Channel names are sanitised for EXR and compositors; the real names are recorded in
// the metadata as decryptomatte/channel/<channel> = <name>.
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/manifest.h>
#include <cryptomatte/node.h>

#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

struct DecryptChannel {
    std::string channel;  // the prefix, then `stem`
    std::string name;     // as in the manifest, or the <float> ID
    IdSet ids;
    // Sanitised and unique: when sanitising leaves no letter or digit, or two names would
    // collide, the ID is appended ("_9623511e"). Also what {name} becomes in file names.
    std::string stem;
};

class Decryptomatte : public Node {
public:
    // layer (the Cryptomatte type's name, ""), matte_list (""), all (false), clamp (false),
    // prefix ("", e.g. "matte.": put before every channel name).
    Decryptomatte();

    std::string_view type_name() const noexcept override { return "Decryptomatte"; }
    using Node::evaluate;
    Frame evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region = std::nullopt,
                   int threads = 0) const override;

    // The channels for a manifest: patterns expanded to the names they match, exclusions
    // applied, raw IDs as their own channel; with `all`, every manifest name. Errors (a bad
    // matte list, nothing selected) and warnings name `where`, the manifest's file and type.
    // What evaluate() computes, and what extract.h streams straight from a file.
    std::vector<DecryptChannel> plan(const Manifest& manifest, Warnings* warnings = nullptr,
                                     const Location& where = {}) const;
};

// [A-Za-z0-9_] kept, anything else '_'; a leading digit gets a '_' in front.
std::string sanitize_channel_name(std::string_view name);

// Throws Error unless `prefix` is a usable channel prefix: [A-Za-z0-9_.] only, e.g. "matte.".
void check_channel_prefix(std::string_view prefix);

}  // namespace cryptomatte
