// The ApiServer in-process, with workers that fail or stall on demand (serve/fake_worker.h): what
// a real failure does to a stream and to the server around it, a timed-out request's job
// cancelled, the work budget, stream ids and their routes, and connections that idle or crawl.
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include "serve/api_server.h"
#include "serve/fake_worker.h"
#include "serve/server_process.h"
#include "serve/sse_events.h"

namespace phasefusion::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
constexpr const char* kJson = "application/json";

// Written out here rather than through serve::is_stream_id, which is under test.
bool is_32_hex(const std::string& s) {
    if (s.size() != 32) return false;
    for (char c : s)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    return true;
}

// An ApiServer on a free loopback port, serving from a thread until destroyed.
class InProcessServer {
  public:
    InProcessServer(serve::ServeLimits limits, int n_workers) {
        serve::ServeOptions o;
        o.host            = "127.0.0.1";
        o.port            = 0;
        o.limits          = limits;
        o.program_version = "test";
        o.model           = bundled_model();
        std::vector<std::unique_ptr<serve::GenerationWorker>> workers;
        for (int i = 0; i < n_workers; ++i)
            workers.push_back(std::make_unique<FaultyModelWorker>(serve::ModelWorker::load(o.model)));
        server_ = std::make_unique<serve::ApiServer>(o, std::move(workers));
        port_   = server_->bind();
        thread_ = std::thread([this] { server_->run(); });
    }
    ~InProcessServer() {
        if (thread_.joinable()) {
            server_->stop();
            thread_.join();
        }
    }
    // What SIGTERM does in `phasefusion serve` (cmd_serve's watcher): stop, then run() returns.
    bool stop_within(std::chrono::seconds limit) {
        auto done = std::async(std::launch::async, [this] {
            server_->stop();
            thread_.join();
        });
        return done.wait_for(limit) == std::future_status::ready;
    }
    std::unique_ptr<httplib::Client> client(int read_timeout_s = 30) const {
        auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
        c->set_read_timeout(read_timeout_s, 0);
        c->set_connection_timeout(5, 0);
        return c;
    }
    int port() const { return port_; }

  private:
    std::unique_ptr<serve::ApiServer> server_;
    int port_ = -1;
    std::thread thread_;
};

// A stream's events as its reader gets them, read on a thread until `end` or `max_frames`.
struct StreamReader {
    std::vector<json> frames;  // read them after thread.join(); frame_count() before
    std::string end_reason;
    int status = 0;
    mutable std::mutex mutex;
    std::thread thread;

    size_t frame_count() const {
        std::lock_guard lock(mutex);
        return frames.size();
    }

    StreamReader(const InProcessServer& s, const std::string& id, size_t max_frames) {
        thread = std::thread([this, &s, id, max_frames] {
            SseEvents events([&](const std::string& name, const json& d) {
                std::lock_guard lock(mutex);
                if (name == "frame") frames.push_back(d);
                if (name == "end") end_reason = d["reason"];
            });
            auto c = s.client(30);
            auto r = c->Get(("/v1/streams/" + id).c_str(), [&](const char* data, size_t n) {
                events.feed(data, n);
                std::lock_guard lock(mutex);
                return frames.size() < max_frames && end_reason.empty();
            });
            status = r ? r->status : -1;
        });
    }
    ~StreamReader() {
        if (thread.joinable()) thread.join();
    }
};

std::string open_stream(const InProcessServer& s, const std::string& text) {
    auto r = s.client()->Post("/v1/streams",
                              json{{"text", text}, {"steps", 2}, {"segment_seconds", 2}}.dump(), kJson);
    EXPECT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
    return r && r->status == 201 ? json::parse(r->body)["id"].get<std::string>() : "";
}

serve::ServeLimits small_limits() {
    serve::ServeLimits l;
    l.workers = 2;
    return l;
}

TEST(ServeFaults, AFailingStreamSegmentClosesThatStreamAndNothingElse) {
    InProcessServer s(small_limits(), 2);
    const std::string good = open_stream(s, "a person walks forward");
    const std::string bad  = open_stream(s, "a person walks");
    ASSERT_FALSE(good.empty() || bad.empty());
    {
        // The reader is there when the failure comes: a new prompt whose segment fails.
        StreamReader failing(s, bad, 100000);
        for (int i = 0; i < 500 && failing.frame_count() < 5; ++i) std::this_thread::sleep_for(10ms);
        auto p = s.client()->Post(("/v1/streams/" + bad + "/prompt").c_str(), R"({"text": "a person FAILs"})",
                                  kJson);
        ASSERT_TRUE(p);
        EXPECT_EQ(p->status, 202);
        failing.thread.join();
        EXPECT_EQ(failing.end_reason, "generation failed");
        EXPECT_GE(failing.frames.size(), 5u);
    }
    auto c = s.client(5);
    auto h = c->Get("/healthz");
    ASSERT_TRUE(h) << "/healthz does not answer after a stream's segment failed";
    EXPECT_EQ(h->status, 200);
    auto m = c->Get("/metrics");
    ASSERT_TRUE(m) << "/metrics does not answer after a stream's segment failed";
    EXPECT_GE(json::parse(m->body)["generate"]["errors"].get<long>(), 1);
    EXPECT_EQ(c->Get(("/v1/streams/" + bad).c_str())->status, 404);
    EXPECT_EQ(
        c->Post(("/v1/streams/" + bad + "/prompt").c_str(), R"({"text": "a person jumps"})", kJson)->status,
        404);
    {
        StreamReader other(s, good, 30);
        other.thread.join();
        EXPECT_EQ(other.frames.size(), 30u) << "the other stream stopped: " << other.end_reason;
    }
    EXPECT_TRUE(s.stop_within(20s)) << "the server does not stop after a stream's segment failed";
}

// What `serve` runs: run_until with the signal flag. It returns when the flag turns true, and
// when something else stops the server (then its watcher is still polling while run_until ends:
// under the tsan preset a plain bool between the two is a reported race, issue 28's `done`).
TEST(ServeFaults, RunUntilReturnsWhenAskedAndWhenStoppedOtherwise) {
    for (const bool by_flag : {true, false}) {
        SCOPED_TRACE(by_flag ? "by its flag" : "by stop()");
        serve::ServeOptions o;
        o.host  = "127.0.0.1";
        o.port  = 0;
        o.model = bundled_model();
        std::vector<std::unique_ptr<serve::GenerationWorker>> workers;
        workers.push_back(std::make_unique<FaultyModelWorker>(serve::ModelWorker::load(o.model)));
        serve::ApiServer server(o, std::move(workers));
        const int port = server.bind();
        std::atomic<bool> asked{false};
        auto served = std::async(std::launch::async, [&] { server.run_until([&] { return asked.load(); }); });
        httplib::Client c("127.0.0.1", port);
        c.set_read_timeout(5, 0);
        auto h = c.Get("/healthz");
        ASSERT_TRUE(h);
        EXPECT_EQ(h->status, 200);
        if (by_flag)
            asked = true;
        else
            server.stop();
        EXPECT_EQ(served.wait_for(20s), std::future_status::ready) << "run_until did not return";
    }
}

TEST(ServeFaults, ATimedOutRequestsJobIsCancelledAndFreesItsWorker) {
    serve::ServeLimits l = small_limits();
    l.request_timeout_s  = 1;
    InProcessServer s(l, 1);
    FaultyModelWorker::stalled_steps() = 0;
    auto c                             = s.client(30);
    auto stalled =
        c->Post("/v1/generate", R"({"prompts": [{"text": "a person STALLs", "seconds": 1}]})", kJson);
    ASSERT_TRUE(stalled);
    EXPECT_EQ(stalled->status, 503);
    // The only worker is free again: this one is answered within its own timeout.
    auto next = c->Post("/v1/generate",
                        R"({"prompts": [{"text": "a person walks", "seconds": 1}], "steps": 2})", kJson);
    ASSERT_TRUE(next);
    EXPECT_EQ(next->status, 200) << next->body.substr(0, 200);
    EXPECT_LT(FaultyModelWorker::stalled_steps().load(), 3000) << "the stalled job ran to its end";
    const json m = json::parse(c->Get("/metrics")->body);
    EXPECT_EQ(m["generate"]["cancelled"], 1);
}

TEST(ServeFaults, WorkOverTheBudgetIs422NamingTheLimit) {
    InProcessServer s(small_limits(), 1);
    auto c = s.client();
    json many{{"prompts", json::array()}, {"steps", 100}};
    for (int i = 0; i < 5; ++i) many["prompts"].push_back({{"text", "a person walks"}, {"seconds", 1}});
    auto r = c->Post("/v1/generate", many.dump(), kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 422);
    EXPECT_NE(r->body.find("max_denoiser_calls"), std::string::npos) << r->body;
    EXPECT_NE(r->body.find("\"over_budget\""), std::string::npos) << r->body;
    // 23 fps needs 24 sub-grids: 60 s of it is 28,800 decoded rows.
    r = c->Post("/v1/generate", R"({"prompts": [{"text": "a person walks", "seconds": 60}], "fps": 23})",
                kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 422);
    EXPECT_NE(r->body.find("max_decoded_rows"), std::string::npos) << r->body;
    r = c->Post("/v1/streams", R"({"text": "a person walks", "fps": 23, "segment_seconds": 60})", kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 422);
    // Within it: the same length at 20 fps.
    r = c->Post("/v1/generate", R"({"prompts": [{"text": "a person walks", "seconds": 60}], "steps": 1})",
                kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
}

TEST(ServeFaults, StreamIdsAre32HexDigitsAndOtherIdsAre404) {
    InProcessServer s(small_limits(), 1);
    const std::string id = open_stream(s, "a person walks");
    EXPECT_TRUE(is_32_hex(id)) << id;
    auto c = s.client();
    for (const std::string& other : std::vector<std::string>{"not-hex", "0123456789abcdef",
                                                             std::string(32, 'f'), id.substr(0, 31) + "G"}) {
        const std::string path = "/v1/streams/" + other;
        EXPECT_EQ(c->Get(path.c_str())->status, 404) << path;
        EXPECT_EQ(c->Delete(path.c_str())->status, 404) << path;
        EXPECT_EQ(c->Post((path + "/prompt").c_str(), R"({"text": "a person jumps"})", kJson)->status, 404)
            << path;
    }
    ASSERT_EQ(c->Delete(("/v1/streams/" + id).c_str())->status, 200);
    EXPECT_EQ(
        c->Post(("/v1/streams/" + id + "/prompt").c_str(), R"({"text": "a person jumps"})", kJson)->status,
        404);
}

TEST(ServeFaults, ProvenanceStepsAreTheRequestsNotTheirSum) {
    InProcessServer s(small_limits(), 1);
    auto r = s.client()->Post("/v1/generate",
                              R"({"prompts": [{"text": "a person walks", "seconds": 1},
                                              {"text": "a person jumps", "seconds": 1,
                                               "mix": {"text": "a person waves"}}], "steps": 3})",
                              kJson);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body.substr(0, 200);
    EXPECT_EQ(json::parse(r->body)["provenance"]["request"]["steps"], 3);
}

// A socket to the server that has sent `bytes` (and keeps its end open).
int connect_and_send(int port, const std::string& bytes) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family      = AF_INET;
    a.sin_port        = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    if (!bytes.empty()) {
        EXPECT_EQ(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL), static_cast<ssize_t>(bytes.size()));
    }
    return fd;
}

// Issue 28's starvation: 200 idle keep-alive connections and 50 clients sending their headers a
// byte a second used to hold every thread of the pool (34 here), so that /healthz got none; so
// would 40 clients sending a body a byte a second.
TEST(ServeFaults, IdleAndSlowConnectionsDoNotStarveOthers) {
    serve::ServeLimits l     = small_limits();
    l.keep_alive_timeout_s   = 30;  // idle connections stay for the whole test
    l.request_read_timeout_s = 30;
    InProcessServer s(l, 1);
    std::vector<int> fds;
    for (int i = 0; i < 200; ++i) {
        const int fd = connect_and_send(s.port(), "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n");
        char buf[512];
        EXPECT_GT(::recv(fd, buf, sizeof buf, 0), 0);  // answered; now idle, kept alive
        fds.push_back(fd);
    }
    std::vector<int> slow;
    for (int i = 0; i < 50; ++i) slow.push_back(connect_and_send(s.port(), "GET /healthz HTTP/1.1\r\nHo"));
    // And 40 whose headers are whole but whose body crawls: more than the 34 threads too.
    for (int i = 0; i < 40; ++i)
        slow.push_back(
            connect_and_send(s.port(), "POST /v1/generate HTTP/1.1\r\nContent-Length: 500\r\n\r\n{"));
    std::atomic<bool> stop{false};
    std::thread dripper([&] {
        while (!stop) {
            for (int fd : slow) (void)::send(fd, "s", 1, MSG_NOSIGNAL);
            std::this_thread::sleep_for(1s);
        }
    });
    auto c = s.client(3);
    for (int i = 0; i < 20; ++i) {
        auto h = c->Get("/healthz");
        if (!h) {
            ADD_FAILURE() << "request " << i << ": /healthz got no answer within 3 s";
            break;
        }
        EXPECT_EQ(h->status, 200);
        auto m = c->Get("/metrics");
        if (!m) {
            ADD_FAILURE() << "request " << i << ": /metrics got no answer within 3 s";
            break;
        }
        EXPECT_GE(json::parse(m->body)["connections"]["open"].get<int>(), 290);
    }
    stop = true;
    dripper.join();
    for (int fd : fds) ::close(fd);
    for (int fd : slow) ::close(fd);
}

TEST(ServeFaults, ConnectionsBeyondTheCapAre503) {
    serve::ServeLimits l   = small_limits();
    l.max_connections      = 20;
    l.keep_alive_timeout_s = 30;
    InProcessServer s(l, 1);
    std::vector<int> fds;
    for (int i = 0; i < 20; ++i) fds.push_back(connect_and_send(s.port(), ""));
    std::this_thread::sleep_for(200ms);
    auto r = s.client(3)->Get("/healthz");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 503);
    for (int fd : fds) ::close(fd);
    std::this_thread::sleep_for(200ms);
    r = s.client(3)->Get("/healthz");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    // The gate's answer is counted like any other.
    const json m = json::parse(s.client(3)->Get("/metrics")->body);
    EXPECT_EQ(m["requests"]["by_route"]["connection"], 1);
    EXPECT_EQ(m["requests"]["by_status"]["503"], 1);
    EXPECT_EQ(m["connections"]["refused"], 1);
}

}  // namespace
}  // namespace phasefusion::test
