// Finding a Cryptomatte type by the name a person gives: renderers spell the same type
// CryptoObject (Blender, Karma), crypto_object (Arnold) and ViewLayer.CryptoObject (Blender
// multilayer). CryptomatteFile::type and Frame::cryptomatte both look types up through this.
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/file.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {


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

// Throws Error(FILE, TYPE, problem) when `type` of `file` cannot be decoded; for every
// operation that reads its pixels.
void require_usable(const CryptomatteFile& file, const CryptomatteType& type);

}  // namespace cryptomatte
