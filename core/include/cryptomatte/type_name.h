// Finding a Cryptomatte type by the name a person gives: renderers spell the same type
// CryptoObject (Blender, Karma), crypto_object (Arnold) and ViewLayer.CryptoObject (Blender
// multilayer). CryptomatteFile::type and Frame::cryptomatte both look types up through this.
#pragma once

#include <cryptomatte/error.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// A type asked for that is not there, ambiguous, or not given where several exist. Hosts
// may add how to choose one (the CLI names its -l flag); the reason names no host's flags.
class UnknownType : public Error {
public:
    UnknownType(std::string file, std::string type, std::string reason)
        : Error(std::move(file), std::move(type), std::move(reason), "unknown-type", HostHint::ChooseType) {}
};

// The index in `names` of the type `wanted` names: the exact name first; else the only name
// equal to it ignoring case, '_', '.', a view-layer prefix ("ViewLayer.") and a leading
// "cryptomatte" or "crypto" (so "asset" finds Clarisse's cryptomatte_asset); nullopt when none
// does. Throws UnknownType(file, wanted, "matches several types: did you mean a or b?")
// when several do.
std::optional<std::size_t> match_type_name(std::string_view wanted, const std::vector<std::string>& names,
                                           const std::string& file = {});

// The names close to `wanted` (a typo away, in that loose form), for "did you mean".
std::vector<std::string> similar_type_names(std::string_view wanted, const std::vector<std::string>& names);

// The UnknownType for a name that matched nothing: "no such Cryptomatte type; did you mean
// CryptoObject?" when one is close, else "no such Cryptomatte type; available: `available`".
UnknownType no_such_type(const std::string& file, std::string_view wanted, const std::vector<std::string>& names,
                         const std::string& available);

}  // namespace cryptomatte
