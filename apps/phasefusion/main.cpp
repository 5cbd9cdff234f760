#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <map>
#include <string_view>

#include "command.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "core/runtime.h"

extern const char* const kPhasefusionVersion;

namespace {

int report(const phasefusion::Error& e) {
    std::fprintf(stderr, "phasefusion: error: %s\n", e.what());
    switch (e.kind()) {
        case phasefusion::ErrorKind::BadInput:
        case phasefusion::ErrorKind::Io:
            return 2;
        case phasefusion::ErrorKind::Cancelled:
            return 130;
        case phasefusion::ErrorKind::Internal:
            return 1;
    }
    return 1;
}

}  // namespace

// Whether the command runs on the torch-free runtime (src/infer), where libtorch's OpenMP settings,
// and the re-exec that applies them, are not needed (issue 19: no re-exec on the generation path).
static bool torch_free_command(int argc, char** argv) {
#ifndef PF_HAVE_TORCH
    (void)argc;
    (void)argv;
    return true;
#else
    for (int i = 1; i < argc; ++i)
        if (argv[i][0] != '-') return std::string_view(argv[i]) == "generate";
    return false;
#endif
}

int main(int argc, char** argv) {
    if (!torch_free_command(argc, argv)) phasefusion::ensure_runtime_environment(argc, argv);

    CLI::App app{"PhaseFusion: text to human motion of any length (periodic phase autoencoder + diffusion)",
                 "phasefusion"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("phasefusion ") + kPhasefusionVersion);
    bool verbose = false, quiet = false;
    app.add_flag("-v,--verbose", verbose, "Log debug messages to stderr");
    app.add_flag("-q,--quiet", quiet, "Log only errors");

    std::map<CLI::App*, phasefusion::cli::RunFn> runs;
    for (const auto& spec : phasefusion::cli::all_commands()) {
        CLI::App* sub = app.add_subcommand(spec.name, spec.summary);
        runs[sub]     = spec.setup(*sub);
    }

    // "phasefusion help CMD" is "phasefusion CMD --help".
    std::vector<std::string> args(argv + 1, argv + argc);
    if (!args.empty() && args[0] == "help") {
        args.erase(args.begin());
        args.push_back("--help");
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
    phasefusion::install_interrupt_handler();
    phasefusion::log::set_level(verbose ? phasefusion::log::Level::Debug
                                : quiet ? phasefusion::log::Level::Error
                                        : phasefusion::log::Level::Info);
    try {
        for (auto& [sub, run] : runs)
            if (sub->parsed()) return run();
    } catch (const phasefusion::Error& e) {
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
