#include "cli/typo_hints.h"

#include <vector>

#include "common/scene/suggest.h"

namespace rayfarm::cli {
namespace {

bool LooksLikeFlag(const std::string& word) { return word.size() > 1 && word[0] == '-'; }

// Every spelling of every flag `cmd` takes, as typed: "--width", "-o".
std::vector<std::string> FlagSpellings(const CLI::App& cmd) {
    std::vector<std::string> names;
    for (const CLI::Option* option : cmd.get_options()) {
        for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
        for (const std::string& name : option->get_snames()) names.push_back("-" + name);
    }
    return names;
}

std::string UnknownOption(const std::string& typed, const CLI::App& cmd, const CLI::App& app) {
    // "--wdith=100" is one word on the command line; only the name is the typo.
    const std::string name = typed.substr(0, typed.find('='));
    std::vector<std::string> candidates = FlagSpellings(cmd);
    if (&cmd != &app) {
        for (std::string& global : FlagSpellings(app)) candidates.push_back(std::move(global));
    }
    return "unknown option '" + name + "'" + scene::DidYouMean(name, candidates);
}

}  // namespace

std::optional<std::string> DescribeUnknownWord(CLI::App& app) {
    const std::vector<CLI::App*> chosen = app.get_subcommands();
    if (chosen.empty()) {
        std::vector<std::string> verbs;
        for (const CLI::App* verb : app.get_subcommands([](CLI::App*) { return true; })) {
            verbs.push_back(verb->get_name());
        }
        for (const std::string& word : app.remaining()) {
            if (LooksLikeFlag(word)) return UnknownOption(word, app, app);
            std::string message = "unknown command '" + word + "'" + scene::DidYouMean(word, verbs);
            return message;
        }
        return std::nullopt;
    }
    CLI::App& cmd = *chosen.front();
    for (const std::string& word : cmd.remaining()) {
        if (LooksLikeFlag(word)) return UnknownOption(word, cmd, app);
    }
    for (const std::string& word : app.remaining()) {
        if (LooksLikeFlag(word)) return UnknownOption(word, cmd, app);
    }
    return std::nullopt;
}

}  // namespace rayfarm::cli
