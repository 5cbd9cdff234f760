#pragma once

// `phasefusion serve` as a child process on a free loopback port, for the API tests.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/cli_run.h"

namespace httplib {
class Client;
}

namespace phasefusion::test {

class ServerProcess {
  public:
    // Starts `phasefusion serve --host 127.0.0.1 --port 0 --model MODEL EXTRA...` and waits for its
    // "listening on" line (up to 60 s; a failure to start is a test failure).
    ServerProcess(const std::filesystem::path& model, const std::vector<std::string>& extra = {});
    ~ServerProcess();  // SIGTERM, then SIGKILL if it lingers

    bool started() const { return port_ > 0; }
    int port() const { return port_; }
    std::unique_ptr<httplib::Client> client(int read_timeout_s = 60) const;
    // SIGTERM and wait for the exit (up to timeout_s).
    RunResult terminate(int timeout_s = 30);

  private:
    Child child_;
    int port_      = -1;
    bool finished_ = false;
};

// The bundled model, or a test failure naming it when it is missing.
std::filesystem::path bundled_model();

}  // namespace phasefusion::test
