// Arnold's rules for the names that the three standard Cryptomatte types hash (INTEROP.md):
//   object    ns:obj → obj, ns1:ns2:obj → ns2:obj, /a/b/c → c, plain → plain
//   asset     ns:obj → ns,  ns1:ns2:obj → ns1,     /a/b/c → /a/b, plain → default
//   material  ns:mat → mat, /hier/mat|surface → mat
#pragma once

#include <string>
#include <string_view>

namespace cryptomatte::render {

// Which name a Cryptomatte type records for a sample.
enum class NameRule { Object, Asset, Material };

std::string object_name(std::string_view full_name);
std::string asset_name(std::string_view full_name);
std::string material_name(std::string_view full_name);

// The name `rule` takes from an object's full name and its material's.
std::string name_for(NameRule rule, std::string_view object, std::string_view material);

}  // namespace cryptomatte::render
