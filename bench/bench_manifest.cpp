// Manifest at scale: a 1,000,000-name manifest parsed and indexed both ways, the pattern *foo*
// resolved over it, and its tree by namespace built (with the memory the tree holds). Prints
// median seconds, one "measure value" line each.
#include <cryptomatte/manifest.h>
#include <cryptomatte/manifest_tree.h>
#include <cryptomatte/matte_list.h>

#include <fmt/format.h>

#include "median_seconds.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

// The process's resident memory, in KB (/proc/self/statm's second field, in pages).
long resident_kb() {
    long pages = 0, resident = 0;
    std::ifstream("/proc/self/statm") >> pages >> resident;
    return resident * 4;
}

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
    // The tree's memory first, from one kept tree; then its build time.
    const long before = resident_kb();
    long held_kb = 0;
    std::size_t nodes = 0;
    {
        const cryptomatte::ManifestTree kept(manifest);
        held_kb = resident_kb() - before;
        nodes = kept.nodes().size();
    }
    const double tree = median_seconds(runs, [&] { nodes = cryptomatte::ManifestTree(manifest).nodes().size(); });
    fmt::print("manifest_names {}\nmanifest_bytes {}\nmanifest_parse_index {:.4f}\npattern_resolve {:.4f}\n"
               "pattern_matches {}\ntree_build {:.4f}\ntree_nodes {}\ntree_mb {}\n",
               manifest.size(), json.size(), parse, resolve, matched, tree, nodes, held_kb / 1024);
    return manifest.size() == static_cast<std::size_t>(names) ? 0 : 1;
}
