// The split of issue 19: `phasefusion` links no libtorch and hands the training commands to
// `phasefusion-torch` and `serve` to `phasefusion-serve` beside it; the user sees one program with
// every command.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <regex>
#include <set>

#include "cli_run.h"

namespace phasefusion::test {
namespace {
namespace fs = std::filesystem;

// The command names of a --help text (the indented words under "Subcommands:").
std::set<std::string> listed_commands(const std::string& help) {
    std::set<std::string> names;
    const size_t at = help.find("Subcommands:");
    if (at == std::string::npos) return names;
    const std::regex line("\\n  ([a-z][a-z0-9-]*)\\s");
    for (std::sregex_iterator it(help.begin() + at, help.end(), line), end; it != end; ++it)
        names.insert((*it)[1]);
    return names;
}

std::string command_output(const std::string& command) {
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
    EXPECT_TRUE(pipe) << command;
    std::string out;
    std::array<char, 4096> buf{};
    while (pipe && std::fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
    return out;
}

TEST(CliFrontEnd, LinksNeitherLibtorchNorTheServersLibraries) {
    // The dynamic loader's list of what the binary pulls in: no torch, no c10, nor the server's
    // HTTP and TLS libraries (the point of the split: --version and generate start in milliseconds).
    const std::string libs = command_output(std::string("ldd '") + PF_PHASEFUSION_EXE + "'");
    ASSERT_NE(libs.find("libc.so"), std::string::npos) << "ldd printed no libraries:\n" << libs;
    for (const char* name : {"libtorch", "libc10", "libgloo", "libprotobuf", "libcpp-httplib", "libssl"})
        EXPECT_EQ(libs.find(name), std::string::npos) << PF_PHASEFUSION_EXE << " links " << name << ":\n"
                                                      << libs;
}

TEST(CliFrontEnd, HelpListsTheTrainingCommandsToo) {
    RunResult r = run({"--help"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const std::set<std::string> listed = listed_commands(r.out);
    for (const char* name : {"generate", "serve", "sample", "info", "train-pae", "train-diffusion",
                             "pack-model", "evaluate", "train-evaluator"})
        EXPECT_TRUE(listed.count(name)) << "phasefusion --help does not list " << name << ":\n" << r.out;
}

TEST(CliFrontEnd, ServeIsForwardedWithItsFlags) {
    RunResult help = run({"serve", "--help"});
    ASSERT_EQ(help.exit_code, 0) << help.describe();
    EXPECT_NE(help.out.find("Usage: phasefusion serve "), std::string::npos) << help.describe();
    EXPECT_NE(help.out.find("--port"), std::string::npos) << help.describe();
    RunResult bad = run({"serve", "--no-such-flag"});
    EXPECT_EQ(bad.exit_code, 2) << bad.describe();
    EXPECT_NE(bad.err.find("--no-such-flag"), std::string::npos) << bad.describe();
}

TEST(CliFrontEnd, UnknownCommandExits2AndNamesIt) {
    RunResult r = run({"-q", "no-such-command", "--flag"});
    EXPECT_TRUE(is_input_error(r, {"unknown command 'no-such-command'"})) << r.describe();
    EXPECT_NE(r.err.find("--help"), std::string::npos) << r.describe();
}

#ifdef PF_TORCH_EXE
TEST(CliFrontEnd, EveryCommandOfTheTorchExecutableIsListedAndForwarded) {
    RunResult front = run({"--help"});
    ASSERT_EQ(front.exit_code, 0) << front.describe();
    const std::set<std::string> listed = listed_commands(front.out);
    const std::string torch_help       = command_output(std::string("'") + PF_TORCH_EXE + "' --help");
    const std::set<std::string> torch  = listed_commands(torch_help);
    ASSERT_GE(torch.size(), 10u) << torch_help;
    for (const std::string& name : torch) {
        EXPECT_TRUE(listed.count(name)) << name << " is missing from phasefusion --help";
        // Forwarded: the usage is the torch executable's, under the name the user typed.
        RunResult help = run({name, "--help"});
        EXPECT_EQ(help.exit_code, 0) << help.describe();
        EXPECT_NE(help.out.find("Usage: phasefusion " + name + " "), std::string::npos) << help.describe();
        RunResult help2 = run({"help", name});
        EXPECT_EQ(help2.out, help.out) << "'help " << name << "' differs from '" << name << " --help'";
    }
    // Flags after the command reach it: train-pae's own check of --data answers, exit 2.
    RunResult bad = run({"train-pae", "--data", "/no/such/folder", "--out", "/tmp/pf-no-out"});
    EXPECT_TRUE(is_input_error(bad, {"/no/such/folder"})) << bad.describe();
    EXPECT_FALSE(fs::exists("/tmp/pf-no-out"));
}
#else
TEST(CliFrontEnd, TrainingCommandsWithoutLibtorchSayWhatToInstall) {
    RunResult r = run({"train-pae", "--data", "d", "--out", "o"});
    EXPECT_TRUE(is_input_error(r, {"'train-pae' runs on libtorch", "install-deps.sh"})) << r.describe();
}
#endif

}  // namespace
}  // namespace phasefusion::test
