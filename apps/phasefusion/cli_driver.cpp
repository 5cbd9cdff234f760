#include "cli_driver.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "command.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"

extern const char* const kPhasefusionVersion;

namespace phasefusion::cli {

namespace {

int report(const Error& e) {
    std::fprintf(stderr, "phasefusion: error: %s\n", e.what());
    switch (e.kind()) {
        case ErrorKind::BadInput:
        case ErrorKind::Io:
            return 2;
        case ErrorKind::Cancelled:
            return 130;
        case ErrorKind::Internal:
            return 1;
    }
    return 1;
}

// Global options are flags only, so the first word that is not an option names the command.
const std::string* command_word(const std::vector<std::string>& args) {
    for (const std::string& a : args)
        if (!a.starts_with('-')) return &a;
    return nullptr;
}

const SetupFn* linked_setup(const std::string& name) {
    for (const auto& c : linked_commands())
        if (c.name == name) return &c.setup;
    return nullptr;
}

std::vector<std::string>& stored_args() {
    static std::vector<std::string> args;
    return args;
}

}  // namespace

const std::vector<std::string>& invocation_args() {
    return stored_args();
}

int run_cli(int argc, char** argv, const Program& program) {
    // "phasefusion help CMD" is "phasefusion CMD --help".
    std::vector<std::string> args(argv + 1, argv + argc);
    if (!args.empty() && args[0] == "help") {
        args.erase(args.begin());
        args.push_back("--help");
    }
    stored_args() = args;

    if (const std::string* word = command_word(args); word && !linked_setup(*word)) {
        const auto& all = command_list();
        auto listed =
            std::find_if(all.begin(), all.end(), [&](const CommandInfo& c) { return c.name == *word; });
        if (listed == all.end() || !program.forward) {
            std::fprintf(stderr,
                         "phasefusion: error: unknown command '%s'\nRun '%s --help' for the commands.\n",
                         word->c_str(), program.name.c_str());
            return 2;
        }
        try {
            program.forward(*listed, args);
        } catch (const Error& e) {
            return report(e);
        }
    }

    CLI::App app{"PhaseFusion: text to human motion of any length (periodic phase autoencoder + diffusion)",
                 program.name};
    app.require_subcommand(1);
    app.set_version_flag("--version", program.name + " " + kPhasefusionVersion);
    bool verbose = false, quiet = false;
    app.add_flag("-v,--verbose", verbose, "Log debug messages to stderr");
    app.add_flag("-q,--quiet", quiet, "Log only errors");

    std::map<CLI::App*, RunFn> runs;
    for (const CommandInfo& c : command_list()) {
        const SetupFn* setup = linked_setup(c.name);
        if (setup) {
            CLI::App* sub = app.add_subcommand(c.name, c.summary);
            runs[sub]     = (*setup)(*sub);
        } else if (program.forward) {
            // Listed for --help only: the command itself was forwarded above.
            app.add_subcommand(c.name, c.summary)->allow_extras();
        }
    }

    std::reverse(args.begin(), args.end());  // CLI11 takes the arguments reversed
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);
        std::string sub;
        for (auto* s : app.get_subcommands()) sub = " " + s->get_name();
        std::fprintf(stderr, "phasefusion: error: %s\nRun 'phasefusion%s --help' for usage.\n", e.what(),
                     sub.c_str());
        return 2;
    }
    install_interrupt_handler();
    log::set_level(verbose ? log::Level::Debug : quiet ? log::Level::Error : log::Level::Info);
    try {
        for (auto& [sub, run] : runs)
            if (sub->parsed()) return run();
    } catch (const Error& e) {
        return report(e);
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "phasefusion: error: out of memory\n");
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "phasefusion: error: internal: %s\n", e.what());
        return 1;
    }
    return 1;
}

}  // namespace phasefusion::cli
