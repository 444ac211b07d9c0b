#include "node_options.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace cryptomatte::cli {

NodeOptions::NodeOptions(CLI::App* cmd, const Node& prototype, std::map<std::string, std::string> flags,
                         std::vector<std::string> skip) {
    cmd->add_option("--params", params_file_, "Node parameters as JSON (docs/nodes.md); flags override");
    for (const ParamSpec& spec : prototype.parameters().specs()) {
        if (std::find(skip.begin(), skip.end(), spec.name) != skip.end()) continue;
        auto value = std::make_unique<Value>();
        value->name = spec.name;
        std::string flag = spec.name;
        std::replace(flag.begin(), flag.end(), '_', '-');
        flag = flags.count(spec.name) ? flags[spec.name] : "--" + flag;
        std::string help = spec.help;
        if (spec.kind == ParamKind::Choice) help += fmt::format(" ({})", fmt::join(spec.choices, "|"));
        if (spec.kind == ParamKind::Bool) {
            value->flag = true;
            value->option = cmd->add_flag(flag, value->flag_value, help);
        } else {
            // Checked while parsing, by the parameters' own rules, so a bad value is a usage error.
            const std::string name = spec.name;
            value->option = cmd->add_option(flag, value->text, help)->check(CLI::Validator(
                [parameters = prototype.parameters(), name](std::string& text) -> std::string {
                    try {
                        Parameters copy = parameters;
                        copy.set_from_text(name, text);
                        return {};
                    } catch (const ParameterError& e) {
                        return e.problem();  // CLI11 names the flag
                    } catch (const Error& e) {
                        return e.reason();
                    }
                },
                "", "parameter"));
        }
        values_.push_back(std::move(value));
    }
}

void NodeOptions::apply(Node& node) const {
    if (!params_file_.empty()) {
        std::ifstream in(params_file_);
        if (!in) throw Error(params_file_, {}, "cannot read the parameters file");
        std::stringstream text;
        text << in.rdbuf();
        node.parameters().from_json(text.str(), params_file_);
    }
    for (const auto& v : values_) {
        if (v->option->count() == 0) continue;
        if (v->flag) node.parameters().set(v->name, true);
        else node.parameters().set_from_text(v->name, v->text);
    }
}

}  // namespace cryptomatte::cli
