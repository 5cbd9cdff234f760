#include "serve/api_server.h"

#include <fmt/format.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/log.h"
#include "model/generate_settings.h"
#include "model/generation_output.h"
#include "model/text_to_motion.h"
#include "motion/hml_skeleton.h"
#include "serve/api_request.h"
#include "serve/gated_http_server.h"
#include "serve/generation_worker.h"
#include "serve/http_error.h"
#include "serve/job_queue.h"
#include "serve/server_metrics.h"
#include "serve/static_files.h"
#include "serve/stream_registry.h"
#include "serve/work_budget.h"

namespace phasefusion::serve {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kJson = "application/json";

void send_error(httplib::Response& res, int status, const std::string& code, const std::string& message) {
    res.status = status;
    res.set_content(error_body(status, code, message), kJson);
}

// BadInput from parsing a body: bad_json when it is not JSON at all.
void send_input_error(httplib::Response& res, const Error& e) {
    send_error(res, 400, e.where().field == "body" ? "bad_json" : "bad_request", describe_input_error(e));
}

// The label /metrics counts a request under: the route, not the stream's id or a file's name.
std::string route_of(const httplib::Request& req) {
    const std::string& p = req.path;
    if (p == "/healthz" || p == "/metrics" || p == "/v1/model" || p == "/v1/generate" || p == "/v1/streams")
        return p;
    if (p.rfind("/v1/streams/", 0) == 0)
        return p.size() > 7 && p.compare(p.size() - 7, 7, "/prompt") == 0 ? "/v1/streams/{id}/prompt"
                                                                          : "/v1/streams/{id}";
    if (p.rfind("/v1/", 0) == 0) return "/v1/other";
    return "static";
}

bool is_api_route(const std::string& route) {
    return route != "static" && route != "/v1/other";
}

std::string frame_event(const MotionStream::SentFrame& f) {
    std::string out =
        fmt::format("event: frame\ndata: {{\"i\": {}, \"segment\": {}, \"joints\": [", f.index, f.segment);
    for (size_t j = 0; j + 2 < f.joints.size(); j += 3)
        out += fmt::format("{}[{:.5f},{:.5f},{:.5f}]", j ? "," : "", f.joints[j], f.joints[j + 1],
                           f.joints[j + 2]);
    out += "]}\n\n";
    return out;
}

std::string event(const char* name, const json& data) {
    return fmt::format("event: {}\ndata: {}\n\n", name,
                       data.dump(-1, ' ', false, json::error_handler_t::replace));
}

std::string read_whole_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

const char* kNoViewerPage =
    "<!doctype html><html><head><meta charset=\"utf-8\"><title>PhaseFusion</title></head><body>"
    "<h1>PhaseFusion server</h1><p>The viewer is not built into this server's web folder "
    "(--web-dir). The API is at <a href=\"/v1/model\">/v1/model</a>, <code>POST /v1/generate</code> "
    "and <code>/v1/streams</code> (docs/serve.md).</p></body></html>\n";

// One /v1/generate job's result, shared by the handler that waits and the worker that makes it.
struct GenerateResult {
    std::mutex mutex;
    std::condition_variable done_cv;
    bool done = false, abandoned = false;
    int status = 200;
    std::string code, message, bytes;
    int frames     = 0;
    double seconds = 0;
};

}  // namespace

struct ApiServer::Impl {
    ServeOptions opts;
    model::ModelInfo info;
    std::string model_json;
    std::unique_ptr<JobQueue> queue;
    ServerMetrics metrics;
    std::unique_ptr<StreamRegistry> streams;
    StaticFiles web;
    GatedHttpServer http;
    std::atomic<bool> draining{false};
    int port = -1;

    // The gate's own answers count under the route "connection".
    explicit Impl(ServeOptions o)
        : opts(std::move(o)), web(opts.web_dir), http(http_limits(opts.limits), [this](int status) {
              metrics.count_request("connection", status);
          }) {}

    // Threads for requests whose headers have come: a reader per stream, a waiting caller per
    // queued or running job, and some for everything quick (/healthz, /metrics, files).
    static GatedServerLimits http_limits(const ServeLimits& L) {
        GatedServerLimits h;
        h.workers                     = L.max_streams + L.queue_capacity + L.workers + 8;
        h.gate.max_connections        = L.max_connections;
        h.gate.request_read_timeout_s = L.request_read_timeout_s;
        h.gate.idle_timeout_s         = L.keep_alive_timeout_s;
        h.gate.max_body_bytes         = L.max_body_bytes;
        return h;
    }

    void start_workers(std::vector<std::unique_ptr<GenerationWorker>> workers) {
        PF_CHECK(!workers.empty(), "a server needs a worker");
        const int n    = static_cast<int>(workers.size());
        const auto& sk = motion::t2m_skeleton();
        PF_EXPECT_INPUT(workers.front()->feature_dim() == sk.feature_dim(),
                        (Where{opts.model.string(), 0, "pose_dim"}),
                        "{} features: the server writes the 22-joint HumanML3D skeleton only",
                        workers.front()->feature_dim());
        info          = workers.front()->info();
        const auto& L = opts.limits;
        json j        = {{"name", info.name},
                         {"licence", info.licence},
                         {"sha256", info.digest},
                         {"fps", info.fps},
                         {"feature_dim", sk.feature_dim()},
                         {"skeleton", {{"name", sk.name}, {"joints", sk.joint_names}, {"parents", sk.parents}}},
                         {"vocabulary", info.vocabulary},
                         {"limits",
                          {{"max_body_bytes", L.max_body_bytes},
                           {"max_prompts", L.max_prompts},
                           {"max_text_chars", L.max_text_chars},
                           {"max_seconds", L.max_seconds},
                           {"max_total_seconds", L.max_total_seconds},
                           {"min_fps", L.min_fps},
                           {"max_fps", L.max_fps},
                           {"max_steps", L.max_steps},
                           {"max_streams", L.max_streams},
                           {"queue_capacity", L.queue_capacity},
                           {"workers", n},
                           {"request_timeout_s", L.request_timeout_s},
                           {"stream_idle_timeout_s", L.stream_idle_timeout_s},
                           {"max_denoiser_calls", L.max_denoiser_calls},
                           {"max_decoded_rows", L.max_decoded_rows},
                           {"max_connections", L.max_connections},
                           {"request_read_timeout_s", L.request_read_timeout_s},
                           {"keep_alive_timeout_s", L.keep_alive_timeout_s}}},
                         {"defaults",
                          {{"seconds", model::kDefaultSegmentSeconds},
                           {"fps", model::kDefaultFps},
                           {"guidance", model::kDefaultGuidance},
                           {"tempo", model::kDefaultTempo},
                           {"steps", model::kDefaultSteps},
                           {"seed", model::kDefaultSeed}}}};
        model_json    = j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
        queue         = std::make_unique<JobQueue>(std::move(workers), L.queue_capacity);
        streams       = std::make_unique<StreamRegistry>(
            [this](JobQueue::Job job) {
                return queue->submit(std::move(job), true) == JobQueue::Submitted::Accepted;
            },
            [this](double ms, bool ok) { metrics.record_generate(ms, ok); }, L);
    }

    static RequestWork stream_segment_work(const StreamCall& c) {
        model::GenerateRequest q;
        q.fps      = c.fps;
        q.tempo    = c.tempo;
        q.steps    = c.steps;
        q.segments = {model::PromptSegment::of(c.text, segment_frames(c), c.seed)};
        return work_of(q);
    }

    json gauges() const {
        return {{"queue",
                 {{"length", queue->length()},
                  {"capacity", queue->capacity()},
                  {"workers", queue->workers()},
                  {"busy", queue->busy()},
                  {"rejected", queue->rejected()}}},
                {"connections",
                 {{"open", http.open_connections()},
                  {"refused", http.refused_connections()},
                  {"max", opts.limits.max_connections}}},
                {"streams", {{"open", streams->size()}, {"max", opts.limits.max_streams}}}};
    }

    void generate(const httplib::Request& req, httplib::Response& res) {
        if (draining) return send_error(res, 503, "shutting_down", "the server is stopping");
        GenerateCall call;
        try {
            call = parse_generate_call(req.body, opts.limits);
        } catch (const Error& e) {
            return send_input_error(res, e);
        }
        std::optional<model::MotionFormat> format = call.format;
        if (!format) format = format_from_accept(req.get_header_value("Accept"));
        if (!format)
            return send_error(res, 406, "not_acceptable",
                              "Accept names no format we write: application/json, application/x-bvh, "
                              "application/x-npy, model/gltf-binary (or give \"format\")");
        model::GenerateRequest q;
        try {
            q = model::request_from_timeline(call.timeline, call.settings);
        } catch (const Error& e) {
            return send_input_error(res, e);
        }
        if (const auto over = over_budget(work_of(q), opts.limits))
            return send_error(res, 422, "over_budget", *over);
        auto result          = std::make_shared<GenerateResult>();
        const auto submitted = Clock::now();
        const auto kind      = *format;
        // A request that timed out is abandoned: its job stops at the next denoiser step.
        q.on_step = [result](int, int) {
            std::lock_guard lock(result->mutex);
            if (result->abandoned) throw Error(ErrorKind::Cancelled, {}, "the request timed out");
        };
        auto job = [this, result, q, kind, submitted](const GenerationWorker& gen) {
            {
                std::lock_guard lock(result->mutex);
                if (result->abandoned) return;  // its request timed out in the queue
            }
            int status = 200;
            std::string code, message, bytes;
            int frames = 0;
            try {
                const model::GeneratedMotion m = gen.generate(q);
                model::ProvenanceSources src;
                src.model_file      = opts.model;
                src.program_version = opts.program_version;
                const json segs     = model::generated_segments_json(m, q);
                const json prov     = model::generated_provenance_json(m, q, info, src);
                bytes               = model::format_generated_motion(kind, m, segs, prov);
                frames              = m.joints.n_frames;
            } catch (const Error& e) {
                if (e.kind() == ErrorKind::Cancelled) {
                    metrics.count_cancelled();
                    return;
                }
                status  = e.kind() == ErrorKind::BadInput ? 400 : 500;
                code    = status == 400 ? "bad_request" : "internal";
                message = status == 400 ? describe_input_error(e) : e.what();
            } catch (const std::exception& e) {
                status  = 500;
                code    = "internal";
                message = e.what();
            }
            const double ms = std::chrono::duration<double, std::milli>(Clock::now() - submitted).count();
            metrics.record_generate(ms, status == 200);
            std::lock_guard lock(result->mutex);
            result->status  = status;
            result->code    = code;
            result->message = message;
            result->bytes   = std::move(bytes);
            result->frames  = frames;
            result->seconds = ms / 1000;
            result->done    = true;
            result->done_cv.notify_all();
        };
        switch (queue->submit(std::move(job))) {
            case JobQueue::Submitted::Accepted:
                break;
            case JobQueue::Submitted::Full:
                res.set_header("Retry-After", "1");
                return send_error(
                    res, 429, "queue_full",
                    fmt::format("the job queue is full ({} waiting); retry later", queue->capacity()));
            case JobQueue::Submitted::Stopped:
                return send_error(res, 503, "shutting_down", "the server is stopping");
        }
        std::unique_lock lock(result->mutex);
        const auto timeout = std::chrono::duration<double>(opts.limits.request_timeout_s);
        if (!result->done_cv.wait_for(lock, timeout, [&] { return result->done; })) {
            result->abandoned = true;
            return send_error(
                res, 503, "timeout",
                fmt::format("no result within {} s (--request-timeout)", opts.limits.request_timeout_s));
        }
        if (result->status != 200) return send_error(res, result->status, result->code, result->message);
        res.set_header("X-Phasefusion-Frames", std::to_string(result->frames));
        res.set_header("X-Phasefusion-Seconds", fmt::format("{:.3f}", result->seconds));
        res.set_content(std::move(result->bytes), content_type_of(kind));
    }

    void open_stream(const httplib::Request& req, httplib::Response& res) {
        if (draining) return send_error(res, 503, "shutting_down", "the server is stopping");
        StreamCall call;
        try {
            call = parse_stream_call(req.body, opts.limits, false);
        } catch (const Error& e) {
            return send_input_error(res, e);
        }
        if (const auto over = over_budget(stream_segment_work(call), opts.limits))
            return send_error(res, 422, "over_budget", *over);
        auto s = streams->open(call);
        if (!s)
            return send_error(res, 429, "too_many_streams",
                              fmt::format("{} streams are open (--max-streams); DELETE one first",
                                          opts.limits.max_streams));
        res.status = 201;
        res.set_content(
            json{{"id", s->id()}, {"url", "/v1/streams/" + s->id()}, {"fps", s->fps()}}.dump() + "\n", kJson);
    }

    // The stream a route names; null (after answering 404) when there is none or it has ended.
    std::shared_ptr<MotionStream> stream_of(const httplib::Request& req, httplib::Response& res) {
        const std::string id = req.matches[1];
        auto s               = is_stream_id(id) ? streams->find(id) : nullptr;
        if (!s || s->closed()) {
            send_error(res, 404, "not_found", "no such stream (it ended, timed out or never was)");
            return nullptr;
        }
        return s;
    }

    void read_stream(const httplib::Request& req, httplib::Response& res) {
        auto s = stream_of(req, res);
        if (!s) return;
        if (!s->attach()) {
            if (s->closed()) return send_error(res, 404, "not_found", "no such stream (it has ended)");
            return send_error(res, 409, "stream_busy", "the stream already has a reader");
        }
        struct Reader {
            long next = 0, base = 0;
            Clock::time_point t0;
            bool meta   = false;
            int segment = -1;
        };
        auto r  = std::make_shared<Reader>();
        r->next = s->frames_sent();
        res.set_header("Cache-Control", "no-cache");
        res.set_chunked_content_provider(
            "text/event-stream",
            [this, s, r](size_t, httplib::DataSink& sink) {
                const auto& sk = motion::t2m_skeleton();
                if (!r->meta) {
                    r->meta             = true;
                    const std::string m = event(
                        "meta", {{"id", s->id()},
                                 {"fps", s->fps()},
                                 {"skeleton",
                                  {{"name", sk.name}, {"joints", sk.joint_names}, {"parents", sk.parents}}}});
                    return sink.write(m.data(), m.size());
                }
                auto batch = s->wait_frames(r->next, 4, std::chrono::milliseconds(200));
                if (batch.closed) {
                    const std::string e = event("end", {{"reason", batch.reason}});
                    sink.write(e.data(), e.size());
                    sink.done();
                    return true;
                }
                const auto period = std::chrono::duration_cast<Clock::duration>(
                    std::chrono::duration<double>(1.0 / s->fps()));
                for (const auto& f : batch.frames) {
                    auto now = Clock::now();
                    if (r->t0 == Clock::time_point{} ||
                        now > r->t0 + (f.index - r->base) * period + period * 5) {
                        // The first frame, or the stream ran dry: play on from now at the fps.
                        r->t0   = now;
                        r->base = f.index;
                    }
                    std::this_thread::sleep_until(r->t0 + (f.index - r->base) * period);
                    std::string out;
                    if (f.segment != r->segment) {
                        r->segment = f.segment;
                        out += event(
                            "segment",
                            {{"segment", f.segment}, {"text", f.text ? *f.text : ""}, {"start", f.index}});
                    }
                    out += frame_event(f);
                    if (!sink.write(out.data(), out.size())) return false;
                    r->next = f.index + 1;
                    s->mark_sent(r->next);
                    metrics.count_frames_sent(1);
                }
                return true;
            },
            [s](bool) { s->detach(); });
    }

    void prompt_stream(const httplib::Request& req, httplib::Response& res) {
        auto s = stream_of(req, res);
        if (!s) return;
        StreamCall call;
        try {
            call = parse_stream_call(req.body, opts.limits, true);
        } catch (const Error& e) {
            return send_input_error(res, e);
        }
        const auto a = s->set_prompt(call);
        if (!a) return send_error(res, 404, "not_found", "no such stream (it has ended)");
        res.status = 202;
        res.set_content(json{{"segment", a->segment}, {"start", a->start}}.dump() + "\n", kJson);
    }

    void delete_stream(const httplib::Request& req, httplib::Response& res) {
        const std::string id = req.matches[1];
        auto s               = is_stream_id(id) ? streams->remove(id, "deleted") : nullptr;
        if (!s) return send_error(res, 404, "not_found", "no such stream");
        res.set_content(json{{"id", s->id()}, {"frames_sent", s->frames_sent()}}.dump() + "\n", kJson);
    }

    void serve_static(const httplib::Request& req, httplib::Response& res) {
        // GET reaches here for the routes that only take POST (a stream's GET route took valid ids).
        if (const std::string r = route_of(req);
            r == "/v1/generate" || r == "/v1/streams" || r == "/v1/streams/{id}/prompt")
            return send_error(res, 405, "method_not_allowed", req.path + " does not take GET");
        if (req.path.rfind("/v1/", 0) == 0)
            return send_error(res, 404, "not_found", "no such route: " + req.path);
        if (const auto file = web.resolve(req.path)) {
            res.set_content(read_whole_file(*file), mime_type_of(*file));
            return;
        }
        if (req.path == "/" || req.path == "/index.html") {
            res.set_content(kNoViewerPage, "text/html; charset=utf-8");
            return;
        }
        send_error(res, 404, "not_found", "no such file");
    }

    void setup_routes() {
        http.set_payload_max_length(opts.limits.max_body_bytes);
        http.Get("/healthz", [this](const httplib::Request&, httplib::Response& res) {
            if (draining) return send_error(res, 503, "shutting_down", "the server is stopping");
            res.set_content("{\"status\": \"ok\"}\n", kJson);
        });
        http.Get("/v1/model", [this](const httplib::Request&, httplib::Response& res) {
            res.set_content(model_json, kJson);
        });
        http.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
            res.set_content(metrics.to_json(gauges()).dump(1) + "\n", kJson);
        });
        http.Post("/v1/generate",
                  [this](const httplib::Request& q, httplib::Response& r) { generate(q, r); });
        http.Post("/v1/streams",
                  [this](const httplib::Request& q, httplib::Response& r) { open_stream(q, r); });
        // Any id reaches the handlers, which answer 404 for one that is not a stream's.
        http.Get("/v1/streams/([^/]+)",
                 [this](const httplib::Request& q, httplib::Response& r) { read_stream(q, r); });
        http.Post("/v1/streams/([^/]+)/prompt",
                  [this](const httplib::Request& q, httplib::Response& r) { prompt_stream(q, r); });
        http.Delete("/v1/streams/([^/]+)",
                    [this](const httplib::Request& q, httplib::Response& r) { delete_stream(q, r); });
        http.Get("/.*", [this](const httplib::Request& q, httplib::Response& r) { serve_static(q, r); });
        http.set_exception_handler(
            [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
                std::string what = "unknown exception";
                try {
                    if (ep) std::rethrow_exception(ep);
                } catch (const std::exception& e) {
                    what = e.what();
                } catch (...) {
                }
                log::warn("serve", "handler failed: {}", what);
                send_error(res, 500, "internal", what);
            });
        // Statuses that httplib answers itself (no route, body too large, bad request line) get
        // the same JSON errors as ours; a known route asked with another method is 405.
        http.set_error_handler(
            httplib::Server::HandlerWithResponse([this](const httplib::Request& req, httplib::Response& res) {
                if (!res.body.empty() || res.is_chunked_content_provider_)
                    return httplib::Server::HandlerResponse::Unhandled;
                if (res.status == 404 && is_api_route(route_of(req))) res.status = 405;
                std::string message = fmt::format("HTTP {}", res.status);
                if (res.status == 404) message = "no such route: " + req.path;
                if (res.status == 405) message = fmt::format("{} does not take {}", req.path, req.method);
                if (res.status == 413)
                    message = fmt::format("the body is larger than {} bytes", opts.limits.max_body_bytes);
                send_error(res, res.status, default_error_code(res.status), message);
                return httplib::Server::HandlerResponse::Handled;
            }));
        http.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
            metrics.count_request(route_of(req), res.status);
        });
    }
};

ApiServer::ApiServer(ServeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
    std::vector<std::unique_ptr<GenerationWorker>> workers;
    for (int i = 0; i < std::max(1, impl_->opts.limits.workers); ++i)
        workers.push_back(ModelWorker::load(impl_->opts.model));
    impl_->start_workers(std::move(workers));
    impl_->setup_routes();
}

ApiServer::ApiServer(ServeOptions options, std::vector<std::unique_ptr<GenerationWorker>> workers)
    : impl_(std::make_unique<Impl>(std::move(options))) {
    impl_->start_workers(std::move(workers));
    impl_->setup_routes();
}

ApiServer::~ApiServer() {
    stop();
    impl_->http.shut_down_connections();
    if (impl_->queue) impl_->queue->stop();
}

int ApiServer::bind() {
    auto& I = *impl_;
    if (I.opts.port == 0) {
        I.port = I.http.bind_to_any_port(I.opts.host);
    } else {
        I.port = I.http.bind_to_port(I.opts.host, I.opts.port) ? I.opts.port : -1;
    }
    PF_EXPECT_INPUT(I.port > 0, (Where{"", 0, "--port"}),
                    "cannot listen on {}:{} (in use, or not an address here)", I.opts.host, I.opts.port);
    I.http.widen_backlog();
    return I.port;
}

void ApiServer::run() {
    impl_->http.listen_after_bind();
    impl_->streams->close_all("shutting down");
    impl_->http.shut_down_connections();  // the requests being answered finish first
    impl_->queue->stop();
}

void ApiServer::run_until(const std::function<bool()>& stop_requested) {
    // Written here after run() returns and read by the watcher: atomic (issue 28 found a plain
    // bool in its place).
    std::atomic<bool> done{false};
    std::thread watcher([&] {
        while (!done && !stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (!done) {
            log::info("serve", "stopping: draining the jobs in flight");
            stop();
        }
    });
    run();
    done = true;
    watcher.join();
}

void ApiServer::stop() {
    impl_->draining = true;
    if (impl_->streams) impl_->streams->close_all("shutting down");
    impl_->http.stop();
}

}  // namespace phasefusion::serve
