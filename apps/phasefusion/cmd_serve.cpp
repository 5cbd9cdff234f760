// `phasefusion serve`: the text-to-motion HTTP API and the viewer (docs/serve.md).
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>

#include "command.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "model/model_file.h"
#include "serve/api_server.h"

extern const char* const kPhasefusionVersion;

namespace phasefusion::cli {

namespace fs = std::filesystem;

namespace {

struct ServeFlags {
    std::string model, host = "127.0.0.1", web_dir;
    int port = 8080;
    serve::ServeLimits limits;
};

// The build copies the viewer into web/ beside the binary.
fs::path default_web_dir() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path("web") : exe.parent_path() / "web";
}

}  // namespace

RunFn setup_serve(CLI::App& app) {
    auto f = std::make_shared<ServeFlags>();
    app.add_option("--model", f->model, "Model file (default: the bundled models/phasefusion-default.pfb)");
    app.add_option("--host", f->host, "Address to listen on (loopback unless you say otherwise)")
        ->capture_default_str();
    app.add_option("--port", f->port, "Port to listen on (0: a free one, printed on stdout)")
        ->capture_default_str()
        ->check(CLI::Range(0, 65535));
    app.add_option("--workers", f->limits.workers, "Generation threads, each with its own copy of the model")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
    app.add_option("--queue", f->limits.queue_capacity, "Jobs that may wait for a worker (then 429)")
        ->capture_default_str()
        ->check(CLI::Range(1, 10000));
    app.add_option("--max-streams", f->limits.max_streams, "Streams open at once (then 429)")
        ->capture_default_str()
        ->check(CLI::Range(0, 1000));
    app.add_option("--request-timeout", f->limits.request_timeout_s,
                   "Seconds a generate request may wait and run")
        ->capture_default_str()
        ->check(CLI::Range(1.0, 3600.0));
    app.add_option("--stream-idle-timeout", f->limits.stream_idle_timeout_s,
                   "Seconds a stream without a reader stays open")
        ->capture_default_str()
        ->check(CLI::Range(1.0, 86400.0));
    app.add_option("--max-connections", f->limits.max_connections,
                   "Client connections open at once, idle ones included (then 503)")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    app.add_option("--web-dir", f->web_dir, "The viewer's files (default: web/ beside the binary)");
    return [f]() {
        serve::ServeOptions o;
        o.model = f->model.empty() ? model::default_model_path() : fs::path(f->model);
        PF_EXPECT_INPUT(fs::exists(o.model), (Where{o.model.string(), 0, "--model"}), "no model file here{}",
                        f->model.empty()
                            ? " (the bundled default model is missing from this checkout; pass --model FILE)"
                            : "");
        o.host            = f->host;
        o.port            = f->port;
        o.web_dir         = f->web_dir.empty() ? default_web_dir() : fs::path(f->web_dir);
        o.limits          = f->limits;
        o.program_version = kPhasefusionVersion;
        log::info("serve", "loading {} ({} worker(s))", o.model.string(), o.limits.workers);
        // A reader that hangs up mid-answer must not end the server.
        std::signal(SIGPIPE, SIG_IGN);
        serve::ApiServer server(o);
        const int port = server.bind();
        if (!fs::is_directory(o.web_dir))
            log::warn("serve", "no viewer at {} (--web-dir): / answers a placeholder page",
                      o.web_dir.string());
        std::fprintf(stdout, "listening on http://%s:%d\n", o.host.c_str(), port);
        std::fflush(stdout);
        // SIGINT/SIGTERM set a flag (core/cancel.h), which run_until turns into a graceful stop.
        server.run_until([] { return cancel_requested(); });
        log::info("serve", "stopped");
        return 0;
    };
}

}  // namespace phasefusion::cli
