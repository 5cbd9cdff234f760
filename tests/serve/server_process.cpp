#include "serve/server_process.h"

#include <httplib.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>

namespace phasefusion::test {

ServerProcess::ServerProcess(const std::filesystem::path& model, const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"serve", "--host",  "127.0.0.1",   "--port",
                                     "0",     "--model", model.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    child_ = start(args);
    if (child_.pid < 0) return;
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (line.find('\n') == std::string::npos && std::chrono::steady_clock::now() < deadline) {
        pollfd p{child_.out_fd, POLLIN, 0};
        if (::poll(&p, 1, 200) <= 0) continue;
        char buf[256];
        const ssize_t n = ::read(child_.out_fd, buf, sizeof buf);
        if (n <= 0) break;
        line.append(buf, static_cast<size_t>(n));
    }
    const auto colon = line.rfind(':');
    if (line.rfind("listening on http://", 0) == 0 && colon != std::string::npos)
        port_ = std::stoi(line.substr(colon + 1));
    if (port_ <= 0) {
        RunResult r = terminate(10);
        ADD_FAILURE() << "the server did not start: " << r.describe() << "\nstdout: " << line;
    }
}

ServerProcess::~ServerProcess() {
    if (!finished_ && child_.pid > 0) terminate(30);
}

std::unique_ptr<httplib::Client> ServerProcess::client(int read_timeout_s) const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
    c->set_read_timeout(read_timeout_s, 0);
    c->set_connection_timeout(5, 0);
    return c;
}

RunResult ServerProcess::terminate(int timeout_s) {
    finished_ = true;
    if (child_.pid > 0) ::kill(child_.pid, SIGTERM);
    return finish(child_, timeout_s);
}

std::filesystem::path bundled_model() {
    const std::filesystem::path p =
        std::filesystem::path(PF_SOURCE_DIR) / "models" / "phasefusion-default.pfb";
    if (!std::filesystem::exists(p)) ADD_FAILURE() << "the bundled model is missing: " << p;
    return p;
}

}  // namespace phasefusion::test
