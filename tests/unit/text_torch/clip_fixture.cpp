#include "clip_fixture.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/atomic_file.h"

namespace phasefusion::test {

namespace {

uint64_t fnv1a(const std::string& bytes) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
    return h;
}

// Debian's interpreter first: a pyenv or venv python3 earlier on PATH usually lacks torch.
std::string python3() {
    if (const char* env = std::getenv("PF_PYTHON3"); env && *env) return env;
    if (std::filesystem::exists("/usr/bin/python3")) return "/usr/bin/python3";
    return "python3";
}

std::string quoted(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

}  // namespace

std::filesystem::path clip_fixture_dir() {
    const std::filesystem::path script =
        std::filesystem::path(PF_SOURCE_DIR) / "tests/fixtures/make_clip_fixture.py";
    const std::string source         = read_file(script);
    const std::filesystem::path root = std::filesystem::path(PF_BINARY_DIR) / "test_fixtures";
    const std::filesystem::path dir  = root / fmt::format("clip-{:016x}", fnv1a(source));
    if (std::filesystem::exists(dir / "expected.json")) return dir;

    std::filesystem::create_directories(root);
    const std::filesystem::path temp = root / fmt::format(".clip-{}-{}", getpid(), fnv1a(source) & 0xffff);
    std::filesystem::remove_all(temp);
    const std::string command =
        quoted(python3()) + " " + quoted(script.string()) + " --out " + quoted(temp.string()) + " 2>&1";
    std::string output;
    int status = -1;
    if (FILE* pipe = popen(command.c_str(), "r")) {
        std::array<char, 4096> buffer{};
        for (size_t n; (n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0;)
            output.append(buffer.data(), n);
        status = pclose(pipe);
    }
    const bool ok = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) {
        std::filesystem::remove_all(temp);
        ADD_FAILURE() << "cannot build the CLIP test fixture: `" << command << "` "
                      << (status != -1 && WIFEXITED(status) ? "exited " + std::to_string(WEXITSTATUS(status))
                                                            : std::string("did not run"))
                      << ". It needs python3 with torch (Debian: python3-torch; scripts/install-deps.sh "
                         "installs it; PF_PYTHON3 picks another interpreter). Output:\n"
                      << output;
        return dir;
    }
    std::error_code ec;
    std::filesystem::rename(temp, dir, ec);  // another process may have won the race: fine
    if (ec) std::filesystem::remove_all(temp);
    return dir;
}

}  // namespace phasefusion::test
