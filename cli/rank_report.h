// What a rewrite did to one type, as repack and merge print it after "OUT: TYPE: ":
// "6 ranks, 2672 pixels reordered, manifest embedded (250 names)", with the coverage --ranks
// dropped when it cut any.
#pragma once

#include <cryptomatte/repack.h>

#include <string>

namespace cryptomatte::cli {

// `reordered`: say how many pixels were reordered (repack; a merge reorders by joining).
std::string rank_report(const RepackedType& type, bool reordered);

}  // namespace cryptomatte::cli
