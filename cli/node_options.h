// Node parameters as command-line flags: one flag per parameter (snake_case becomes
// --kebab-case) plus --params FILE.json. The file is applied first, then the flags given,
// so a flag overrides the file.
#pragma once

#include <CLI/CLI.hpp>

#include <cryptomatte/node.h>

#include <map>
#include <memory>
#include <string>

namespace cryptomatte::cli {

class NodeOptions {
public:
    // `flags` renames parameters' flags (e.g. matte_list -> "-s,--select"); parameters in
    // `skip` get no flag (the command sets them itself).
    NodeOptions(CLI::App* cmd, const Node& prototype, std::map<std::string, std::string> flags = {},
                std::vector<std::string> skip = {});

    void apply(Node& node) const;

private:
    struct Value {
        std::string name;
        std::string text;
        bool flag = false;  // a bool parameter given as a bare flag
        bool flag_value = false;
        CLI::Option* option = nullptr;
    };
    std::string params_file_;
    std::vector<std::unique_ptr<Value>> values_;
};

}  // namespace cryptomatte::cli
