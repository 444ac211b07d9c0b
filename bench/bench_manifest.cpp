// Manifest at scale: a 1,000,000-name manifest parsed and indexed both ways, and the
// pattern *foo* resolved over it. Prints median seconds, one "measure seconds" line each.
#include <cryptomatte/manifest.h>
#include <cryptomatte/matte_list.h>

#include <fmt/format.h>

#include "median_seconds.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    const int names = argc > 1 ? std::stoi(argv[1]) : 1'000'000;
    const int runs = argc > 2 ? std::stoi(argv[2]) : 5;
    // Names like a production manifest: namespaced, numbered, a few holding "foo".
    std::string json = "{";
    for (int i = 0; i < names; ++i) {
        const std::string name = fmt::format("set{}:asset_{}{}:geo_{}", i % 97, i, i % 1000 == 0 ? "_foo" : "", i % 13);
        json += fmt::format("{}\"{}\":\"{}\"", i ? "," : "", name, cryptomatte::id_to_hex(cryptomatte::id_from_name(name)));
    }
    json += "}";

    cryptomatte::Manifest manifest;
    const double parse = median_seconds(runs, [&] { manifest = cryptomatte::Manifest::parse(json, "bench", "bench"); });
    const auto list = cryptomatte::MatteList::parse("*foo*");
    std::size_t matched = 0;
    const double resolve = median_seconds(runs, [&] { matched = list.resolve(&manifest).size(); });
    fmt::print("manifest_names {}\nmanifest_bytes {}\nmanifest_parse_index {:.4f}\npattern_resolve {:.4f}\n"
               "pattern_matches {}\n",
               manifest.size(), json.size(), parse, resolve, matched);
    return manifest.size() == static_cast<std::size_t>(names) ? 0 : 1;
}
