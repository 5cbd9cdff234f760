#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "serve/generation_worker.h"
#include "serve/serve_limits.h"

namespace phasefusion::serve {

struct ServeOptions {
    std::filesystem::path model;  // a model file or folder (model::TextToMotion::load)
    std::string host = "127.0.0.1";
    int port         = 8080;        // 0: any free port
    std::filesystem::path web_dir;  // the viewer's files; need not exist
    ServeLimits limits;
    std::string program_version;  // written into every output's provenance
};

// The HTTP API of docs/serve.md on cpp-httplib: routes, request limits, the job queue, streams,
// metrics and the viewer's static files.
class ApiServer {
  public:
    explicit ApiServer(ServeOptions options);  // loads the model once per worker
    // With these workers instead (tests: a worker that fails or stalls); options.model unused.
    ApiServer(ServeOptions options, std::vector<std::unique_ptr<GenerationWorker>> workers);
    ~ApiServer();
    ApiServer(const ApiServer&)            = delete;
    ApiServer& operator=(const ApiServer&) = delete;

    // Binds the socket; returns the port. BadInput (field --port) when it cannot.
    int bind();
    // Serves until stop(); then lets the jobs in flight finish and returns.
    void run();
    // run(), with a thread that polls `stop_requested` every 100 ms and calls stop() when it turns
    // true (`serve` passes the SIGINT/SIGTERM flag).
    void run_until(const std::function<bool()>& stop_requested);
    // From any thread, a signal watcher included: answers 503 to new work, ends the streams and
    // stops listening.
    void stop();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace phasefusion::serve
