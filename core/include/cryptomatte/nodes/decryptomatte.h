// Decryptomatte: one matte channel per selected name, or per every name, in one pass.
// Channel names are sanitised for EXR and compositors; the real names are recorded in
// the metadata as decryptomatte/channel/<channel> = <name>.
#pragma once

#include <cryptomatte/id_set.h>
#include <cryptomatte/manifest.h>
#include <cryptomatte/node.h>

#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

struct DecryptChannel {
    std::string channel;  // sanitised and unique
    std::string name;     // as in the manifest, or the <float> ID
    IdSet ids;
};

class Decryptomatte : public Node {
public:
    // layer (""), matte_list (""), all (false), clamp (false).
    Decryptomatte();

    std::string_view type_name() const noexcept override { return "Decryptomatte"; }
    using Node::evaluate;
    Frame evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region = std::nullopt,
                   int threads = 0) const override;

    // The channels for a manifest: patterns expanded to the names they match, exclusions
    // applied, raw IDs as their own channel; with `all`, every manifest name. Shared by the
    // streaming CLI path, which computes the same mattes straight from the file.
    std::vector<DecryptChannel> plan(const Manifest& manifest, Warnings* warnings = nullptr) const;
};

// [A-Za-z0-9_] kept, anything else '_'; a leading digit gets a '_' in front.
std::string sanitize_channel_name(std::string_view name);

// The metadata Decryptomatte records for its channels.
void record_decrypt_metadata(FloatImage& image, std::string_view layer,
                             const std::vector<DecryptChannel>& channels);

}  // namespace cryptomatte
