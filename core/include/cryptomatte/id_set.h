// A set of IDs: what a matte list resolves to, and what a matte sums coverage over.
#pragma once

#include <cryptomatte/id.h>

#include <unordered_set>

namespace cryptomatte {

using IdSet = std::unordered_set<Id>;

}  // namespace cryptomatte
