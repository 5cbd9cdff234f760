// Load on `phasefusion serve` over loopback: starts the server as a child process, sends mixed
// requests (a share of them malformed or oversized) at several concurrencies, then generations of
// 196 frames one at a time, and prints one JSON object: latency percentiles and throughput per
// concurrency, answers by status, transport errors, the server's RSS before and after, and whether
// it exited cleanly on SIGTERM (a crash is a signal or a non-zero exit).
#include <arpa/inet.h>
#include <fcntl.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

const char* kUsage =
    "bench_serve --exe PHASEFUSION --model FILE [--requests 10000] [--concurrency 1,8,32]\n"
    "            [--bad-share 0.3] [--generate-share 0.05] [--generate196 20] [--workers 2] [--queue 32]\n"
    "            [--idle-connections 200] [--slow-clients 50] [--probe-ms 20] [--hold-seconds 0]\n"
    "       bench_serve --exe PHASEFUSION --model FILE --stream-seconds 600 [--prompt-every 20]\n"
    "Starts `PHASEFUSION serve --port 0` on loopback and prints one JSON object. With --stream-seconds:\n"
    "holds one stream that long, a new prompt every --prompt-every seconds, and reports frames\n"
    "delivered against expected, the largest gap between frames and the joins' position jumps.\n"
    "--idle-connections and --slow-clients hold that many idle keep-alive connections and clients\n"
    "sending their headers a byte a second open for the whole run (reopened when the server closes\n"
    "them), while GET /healthz is timed every --probe-ms on its own connection; --hold-seconds keeps\n"
    "them (and the probe) going that long after the requests.\n";

struct Args {
    std::string exe, model;
    int requests                 = 10000;
    std::vector<int> concurrency = {1, 8, 32};
    double bad_share = 0.3, generate_share = 0.05;
    int generate196 = 20, workers = 2, queue = 32;
    double stream_seconds = 0, prompt_every = 20;
    int idle_connections = 0, slow_clients = 0, probe_ms = 20;
    double hold_seconds = 0;
};

[[noreturn]] void usage_error(const std::string& what) {
    std::fprintf(stderr, "bench_serve: %s\n%s", what.c_str(), kUsage);
    std::exit(2);
}

Args parse_args(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string k = argv[i];
        if (k == "--help" || k == "-h") {
            std::printf("%s", kUsage);
            std::exit(0);
        }
        if (i + 1 >= argc) usage_error("missing value for " + k);
        const std::string v = argv[++i];
        try {
            if (k == "--exe")
                a.exe = v;
            else if (k == "--model")
                a.model = v;
            else if (k == "--requests")
                a.requests = std::stoi(v);
            else if (k == "--bad-share")
                a.bad_share = std::stod(v);
            else if (k == "--generate-share")
                a.generate_share = std::stod(v);
            else if (k == "--generate196")
                a.generate196 = std::stoi(v);
            else if (k == "--workers")
                a.workers = std::stoi(v);
            else if (k == "--queue")
                a.queue = std::stoi(v);
            else if (k == "--stream-seconds")
                a.stream_seconds = std::stod(v);
            else if (k == "--prompt-every")
                a.prompt_every = std::stod(v);
            else if (k == "--idle-connections")
                a.idle_connections = std::stoi(v);
            else if (k == "--slow-clients")
                a.slow_clients = std::stoi(v);
            else if (k == "--probe-ms")
                a.probe_ms = std::stoi(v);
            else if (k == "--hold-seconds")
                a.hold_seconds = std::stod(v);
            else if (k == "--concurrency") {
                a.concurrency.clear();
                size_t pos = 0;
                while (pos < v.size()) {
                    size_t end = v.find(',', pos);
                    if (end == std::string::npos) end = v.size();
                    a.concurrency.push_back(std::stoi(v.substr(pos, end - pos)));
                    pos = end + 1;
                }
            } else
                usage_error("unknown argument " + k);
        } catch (const std::logic_error&) {
            usage_error("not a number: " + k + " " + v);
        }
    }
    if (a.exe.empty() || a.model.empty()) usage_error("give --exe and --model");
    return a;
}

// A kB field of /proc/PID/status: VmRSS (now) or VmHWM (the peak).
long status_kb(int pid, const std::string& field) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(field, 0) == 0) return std::atol(line.c_str() + field.size());
    return -1;
}

long rss_kb(int pid) {
    return status_kb(pid, "VmRSS:");
}

struct Server {
    int pid = -1, port = -1;
};

Server start_server(const Args& a) {
    std::vector<std::string> args = {a.exe,       "serve",
                                     "--port",    "0",
                                     "--model",   a.model,
                                     "--workers", std::to_string(a.workers),
                                     "--queue",   std::to_string(a.queue)};
    std::vector<char*> argv;
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    int out[2];
    if (::pipe(out) != 0) std::exit(1);
    Server s;
    s.pid = ::fork();
    if (s.pid == 0) {
        ::dup2(out[1], 1);
        const int devnull = ::open("/dev/null", O_WRONLY);
        ::dup2(devnull, 2);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    ::close(out[1]);
    std::string line;
    char buf[256];
    while (line.find('\n') == std::string::npos) {
        pollfd p{out[0], POLLIN, 0};
        if (::poll(&p, 1, 60000) <= 0) break;
        const ssize_t n = ::read(out[0], buf, sizeof buf);
        if (n <= 0) break;
        line.append(buf, static_cast<size_t>(n));
    }
    const auto colon = line.rfind(':');
    if (colon != std::string::npos) s.port = std::atoi(line.c_str() + colon + 1);
    if (s.port <= 0) {
        std::fprintf(stderr, "bench_serve: the server did not start: %s\n", line.c_str());
        std::exit(1);
    }
    return s;
}

double pct(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const double r  = p / 100 * static_cast<double>(v.size() - 1);
    const size_t lo = static_cast<size_t>(r), hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (r - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// One request of the mix: what it is and how it is sent.
struct Request {
    std::string kind, method, path, body;
};

Request pick(std::mt19937_64& rng, const Args& a) {
    std::uniform_real_distribution<double> u(0, 1);
    const double x = u(rng);
    if (x < a.bad_share) {
        static const std::vector<Request> bad = {
            {"bad_json", "POST", "/v1/generate", "{\"prompts\": [{\"text\": "},
            {"wrong_type", "POST", "/v1/generate",
             R"({"prompts": [{"text": "a person walks", "seconds": "2"}]})"},
            {"unknown_field", "POST", "/v1/generate",
             R"({"prompts": [{"text": "a person walks"}], "colour": 1})"},
            {"out_of_range", "POST", "/v1/generate",
             R"({"prompts": [{"text": "a person walks"}], "fps": 1000})"},
            {"oversized", "POST", "/v1/generate", std::string(100 * 1024, '{')},
            {"bad_stream", "POST", "/v1/streams", R"({"text": 7})"},
            {"over_budget", "POST", "/v1/generate",
             R"({"prompts": [{"text": "a", "seconds": 1}, {"text": "b", "seconds": 1}, {"text": "c", "seconds": 1},
                             {"text": "d", "seconds": 1}, {"text": "e", "seconds": 1}], "steps": 100})"},
            {"too_many_prompts", "POST", "/v1/generate",
             [] {
                 json j{{"prompts", json::array()}};
                 for (int i = 0; i < 17; ++i)
                     j["prompts"].push_back({{"text", "a person walks"}, {"seconds", 1}});
                 return j.dump();
             }()},
        };
        return bad[rng() % bad.size()];
    }
    if (x < a.bad_share + a.generate_share)
        return {"generate_20f", "POST", "/v1/generate",
                json{{"prompts", {{{"text", "a person walks forward"}, {"seconds", 1}}}},
                     {"seed", rng() % 1000},
                     {"steps", 10}}
                    .dump()};
    static const std::vector<Request> cheap = {{"healthz", "GET", "/healthz", ""},
                                               {"model", "GET", "/v1/model", ""},
                                               {"metrics", "GET", "/metrics", ""}};
    return cheap[rng() % cheap.size()];
}

bool is_malformed(const std::string& kind) {
    return kind != "generate_20f" && kind != "healthz" && kind != "model" && kind != "metrics";
}

// Requests answered so far (all levels), and the server's RSS after the first 1,000 of them.
std::atomic<long> g_answered{0};
std::atomic<long> g_rss_after_first_1000{-1};

struct Tally {
    std::mutex mutex;
    std::map<std::string, std::vector<double>> latency_ms;  // by kind
    std::map<std::string, long> by_status;
    long transport_errors = 0;
    std::map<std::string, long> transport_errors_by_kind;  // kind: httplib's error
    long well_formed_not_200_or_429 = 0;
    std::map<std::string, long> well_formed_statuses;  // status: count, for those
};

json run_level(const Server& s, const Args& a, int concurrency, int n) {
    Tally t;
    std::atomic<int> next{0};
    const auto t0 = Clock::now();
    std::vector<std::thread> threads;
    for (int c = 0; c < concurrency; ++c)
        threads.emplace_back([&, c] {
            httplib::Client cli("127.0.0.1", s.port);
            cli.set_read_timeout(300, 0);
            std::mt19937_64 rng(static_cast<uint64_t>(concurrency) * 1000003u + static_cast<uint64_t>(c));
            while (next.fetch_add(1) < n) {
                const Request r = pick(rng, a);
                const auto q0   = Clock::now();
                auto res        = r.method == "GET" ? cli.Get(r.path.c_str())
                                                    : cli.Post(r.path.c_str(), r.body, "application/json");
                const double ms = std::chrono::duration<double, std::milli>(Clock::now() - q0).count();
                std::lock_guard lock(t.mutex);
                if (!res) {
                    ++t.transport_errors;
                    ++t.transport_errors_by_kind[r.kind + ": " + httplib::to_string(res.error())];
                    continue;
                }
                t.latency_ms[r.kind].push_back(ms);
                ++t.by_status[std::to_string(res->status)];
                if (!is_malformed(r.kind) && res->status != 200 && res->status != 429) {
                    ++t.well_formed_not_200_or_429;
                    ++t.well_formed_statuses[std::to_string(res->status)];
                }
                if (++g_answered == 1000) g_rss_after_first_1000 = rss_kb(s.pid);
            }
        });
    for (auto& th : threads) th.join();
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    json kinds        = json::object();
    std::vector<double> all;
    for (const auto& [k, v] : t.latency_ms) {
        kinds[k] = {{"n", v.size()}, {"p50_ms", pct(v, 50)}, {"p99_ms", pct(v, 99)}};
        all.insert(all.end(), v.begin(), v.end());
    }
    return {{"concurrency", concurrency},
            {"requests", n},
            {"wall_s", wall},
            {"throughput_rps", n / wall},
            {"p50_ms", pct(all, 50)},
            {"p99_ms", pct(all, 99)},
            {"by_status", t.by_status},
            {"transport_errors", t.transport_errors},
            {"transport_errors_by_kind", t.transport_errors_by_kind},
            {"well_formed_not_200_or_429", t.well_formed_not_200_or_429},
            {"well_formed_statuses", t.well_formed_statuses},
            {"by_kind", kinds}};
}

int connect_loopback(int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family      = AF_INET;
    addr.sin_port        = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        ::close(fd);
        return -1;
    }
    return fd;
}

// Connections that hold the server's attention without asking anything of it: idle keep-alive
// ones (one request answered, then silence) and slow ones (headers a byte a second, never ending).
// Each is reopened when the server closes it, so that the counts hold for the whole run. A probe
// times GET /healthz meanwhile.
class BackgroundLoad {
  public:
    BackgroundLoad(const Server& s, const Args& a) : port_(s.port), a_(a) {
        if (a.idle_connections + a.slow_clients == 0) return;
        threads_.emplace_back([this] { hold(); });
        threads_.emplace_back([this] { probe(); });
    }
    ~BackgroundLoad() { stop(); }
    void stop() {
        stop_ = true;
        for (auto& t : threads_)
            if (t.joinable()) t.join();
        threads_.clear();
    }
    json report() const {
        std::lock_guard lock(mutex_);
        long over_100 = 0;
        for (double ms : probe_ms_) over_100 += ms > 100 ? 1 : 0;
        return {{"idle_connections", a_.idle_connections},
                {"slow_clients", a_.slow_clients},
                {"reopened", reopened_},
                {"connect_failures", connect_failures_.load()},
                {"healthz",
                 {{"n", probe_ms_.size()},
                  {"p50_ms", pct(probe_ms_, 50)},
                  {"p99_ms", pct(probe_ms_, 99)},
                  {"max_ms", probe_ms_.empty() ? 0 : *std::max_element(probe_ms_.begin(), probe_ms_.end())},
                  {"over_100ms", over_100},
                  {"failed", probe_failed_}}}};
    }

  private:
    struct Held {
        int fd    = -1;
        bool slow = false;
    };
    void open_one(Held& h) {
        h.fd = connect_loopback(port_);
        if (h.fd < 0) {
            ++connect_failures_;
            return;
        }
        const std::string first = h.slow ? "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: "
                                         : "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
        (void)!::send(h.fd, first.data(), first.size(), MSG_NOSIGNAL);
    }
    void hold() {
        std::vector<Held> held(static_cast<size_t>(a_.idle_connections + a_.slow_clients));
        for (size_t i = 0; i < held.size(); ++i) {
            held[i].slow = static_cast<int>(i) >= a_.idle_connections;
            open_one(held[i]);
        }
        auto last_drip = Clock::now();
        while (!stop_) {
            std::vector<pollfd> fds;
            for (const auto& h : held) fds.push_back({h.fd, POLLIN, 0});
            ::poll(fds.data(), fds.size(), 100);
            for (size_t i = 0; i < held.size(); ++i) {
                if (held[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
                char buf[4096];
                const ssize_t n = ::recv(held[i].fd, buf, sizeof buf, MSG_DONTWAIT);
                if (n <= 0) {  // closed by the server (idle timeout, header deadline): reopen
                    ::close(held[i].fd);
                    open_one(held[i]);
                    std::lock_guard lock(mutex_);
                    ++reopened_;
                }
                // else: an idle one's answer (or a slow one's 408 before the close): read and drop
            }
            if (Clock::now() - last_drip >= std::chrono::seconds(1)) {
                last_drip = Clock::now();
                for (auto& h : held)
                    if (h.slow && h.fd >= 0) (void)!::send(h.fd, "s", 1, MSG_NOSIGNAL);
            }
        }
        for (auto& h : held)
            if (h.fd >= 0) ::close(h.fd);
    }
    void probe() {
        httplib::Client cli("127.0.0.1", port_);
        cli.set_read_timeout(10, 0);
        cli.set_keep_alive(true);
        std::this_thread::sleep_for(std::chrono::seconds(1));  // the held connections open first
        while (!stop_) {
            const auto q0   = Clock::now();
            auto r          = cli.Get("/healthz");
            const double ms = std::chrono::duration<double, std::milli>(Clock::now() - q0).count();
            {
                std::lock_guard lock(mutex_);
                if (r && r->status == 200)
                    probe_ms_.push_back(ms);
                else
                    ++probe_failed_;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(a_.probe_ms));
        }
    }

    const int port_;
    const Args a_;
    std::atomic<bool> stop_{false};
    mutable std::mutex mutex_;
    std::vector<double> probe_ms_;
    long probe_failed_ = 0, reopened_ = 0;
    std::atomic<long> connect_failures_{0};
    std::vector<std::thread> threads_;
};

// Mean over joints of the distance between frames a and b ([22][3] each).
double joint_distance(const json& a, const json& b) {
    double sum = 0;
    for (size_t j = 0; j < a.size(); ++j)
        sum += std::hypot(a[j][0].get<double>() - b[j][0].get<double>(),
                          a[j][1].get<double>() - b[j][1].get<double>(),
                          a[j][2].get<double>() - b[j][2].get<double>());
    return sum / static_cast<double>(a.size());
}

json run_stream(const Server& s, const Args& a) {
    static const std::vector<std::string> prompts = {"a person walks forward",
                                                     "a person jumps up and down",
                                                     "a person waves with the right hand",
                                                     "a person runs forward",
                                                     "a person turns around",
                                                     "a person walks slowly",
                                                     "a person kicks with the left leg",
                                                     "a person sits down"};
    httplib::Client cli("127.0.0.1", s.port);
    auto op = cli.Post("/v1/streams", json{{"text", prompts[0]}}.dump(), "application/json");
    if (!op || op->status != 201) {
        std::fprintf(stderr, "bench_serve: cannot open a stream\n");
        std::exit(1);
    }
    const std::string id = json::parse(op->body)["id"];
    const double fps     = json::parse(op->body)["fps"];
    struct Got {
        double t;
        long i;
        int segment;
        json joints;
    };
    std::vector<Got> frames;
    std::vector<std::pair<long, std::string>> segment_starts;  // start frame, text
    std::vector<long> prompt_starts;
    std::mutex mutex;
    std::atomic<bool> stop{false};
    const auto t0 = Clock::now();
    std::thread reader([&] {
        httplib::Client rc("127.0.0.1", s.port);
        rc.set_read_timeout(30, 0);
        std::string buf;
        rc.Get(("/v1/streams/" + id).c_str(), [&](const char* data, size_t n) {
            buf.append(data, n);
            size_t pos;
            while ((pos = buf.find("\n\n")) != std::string::npos) {
                const std::string ev = buf.substr(0, pos);
                buf.erase(0, pos + 2);
                const auto nl          = ev.find('\n');
                const std::string name = ev.substr(7, nl - 7);
                const json d           = json::parse(ev.substr(nl + 7));
                const double t         = std::chrono::duration<double>(Clock::now() - t0).count();
                std::lock_guard lock(mutex);
                if (name == "frame") frames.push_back({t, d["i"], d["segment"], d["joints"]});
                if (name == "segment") segment_starts.emplace_back(d["start"], d["text"]);
            }
            return !stop;
        });
    });
    size_t k = 1;
    while (true) {
        const double next = static_cast<double>(k) * a.prompt_every;
        if (next >= a.stream_seconds) break;
        std::this_thread::sleep_until(
            t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(next)));
        auto r = cli.Post(("/v1/streams/" + id + "/prompt").c_str(),
                          json{{"text", prompts[k % prompts.size()]}}.dump(), "application/json");
        if (r && r->status == 202) prompt_starts.push_back(json::parse(r->body)["start"]);
        ++k;
    }
    std::this_thread::sleep_until(
        t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(a.stream_seconds)));
    stop = true;
    cli.Delete(("/v1/streams/" + id).c_str());
    reader.join();
    std::lock_guard lock(mutex);
    // Frames: in order, none missing; gaps between arrivals; the first frame's wait.
    long out_of_order = 0;
    double max_gap    = 0;
    std::vector<double> gaps;
    for (size_t i = 1; i < frames.size(); ++i) {
        if (frames[i].i != frames[i - 1].i + 1) ++out_of_order;
        gaps.push_back((frames[i].t - frames[i - 1].t) * 1000);
        max_gap = std::max(max_gap, gaps.back());
    }
    const double first_t = frames.empty() ? 0 : frames.front().t;
    // Motion per frame away from joins, against the step across each join.
    std::vector<long> seg_starts_all;
    for (const auto& [st, _] : segment_starts)
        if (st > 0) seg_starts_all.push_back(st);
    auto is_join = [&](long i) {
        return std::find(seg_starts_all.begin(), seg_starts_all.end(), i) != seg_starts_all.end();
    };
    std::vector<double> within, prompt_jumps, continuation_jumps;
    for (size_t i = 1; i < frames.size(); ++i) {
        const double d = joint_distance(frames[i - 1].joints, frames[i].joints);
        if (!is_join(frames[i].i)) {
            within.push_back(d);
        } else if (std::find(prompt_starts.begin(), prompt_starts.end(), frames[i].i) !=
                   prompt_starts.end()) {
            prompt_jumps.push_back(d);
        } else {
            continuation_jumps.push_back(d);
        }
    }
    auto stats = [](const std::vector<double>& v) {
        return json{{"n", v.size()},
                    {"p50_m", pct(v, 50)},
                    {"p99_m", pct(v, 99)},
                    {"max_m", v.empty() ? 0 : *std::max_element(v.begin(), v.end())}};
    };
    const double play_s = a.stream_seconds - first_t;
    return {{"seconds", a.stream_seconds},
            {"fps", fps},
            {"prompts_sent", prompt_starts.size()},
            {"first_frame_after_s", first_t},
            {"frames_delivered", frames.size()},
            {"frames_expected", static_cast<long>(play_s * fps)},
            {"frames_out_of_order", out_of_order},
            {"gap_ms", {{"p50", pct(gaps, 50)}, {"p99", pct(gaps, 99)}, {"max", max_gap}}},
            {"segments", segment_starts.size()},
            {"mean_joint_step_within_segments", stats(within)},
            {"mean_joint_step_at_new_prompts", stats(prompt_jumps)},
            {"mean_joint_step_at_continuations", stats(continuation_jumps)}};
}

}  // namespace

int main(int argc, char** argv) {
    const Args a = parse_args(argc, argv);
    ::signal(SIGPIPE, SIG_IGN);
    const Server s = start_server(a);
    if (a.stream_seconds > 0) {
        json out          = run_stream(s, a);
        out["rss_kb_end"] = rss_kb(s.pid);
        ::kill(s.pid, SIGTERM);
        int status = 0;
        ::waitpid(s.pid, &status, 0);
        out["exit"] =
            WIFEXITED(status) ? json{{"code", WEXITSTATUS(status)}} : json{{"signal", WTERMSIG(status)}};
        std::printf("%s\n", out.dump(1).c_str());
        return 0;
    }
    json out = {{"server", {{"workers", a.workers}, {"queue", a.queue}}},
                {"rss_kb_start", rss_kb(s.pid)},
                {"bad_share", a.bad_share},
                {"generate_share", a.generate_share}};
    BackgroundLoad background(s, a);
    if (a.idle_connections + a.slow_clients > 0) std::this_thread::sleep_for(std::chrono::seconds(2));
    json levels   = json::array();
    const int per = a.requests / static_cast<int>(a.concurrency.size());
    for (size_t i = 0; i < a.concurrency.size(); ++i) {
        const int n = i + 1 == a.concurrency.size() ? a.requests - per * static_cast<int>(i) : per;
        levels.push_back(run_level(s, a, a.concurrency[i], n));
        levels.back()["rss_kb_after"] = rss_kb(s.pid);
        std::fprintf(stderr, "bench_serve: concurrency %d done\n", a.concurrency[i]);
    }
    out["levels"] = levels;
    // RSS growth over the run: after the first 1,000 requests against after the last.
    const long rss_end                   = rss_kb(s.pid);
    out["rss_kb_after_first_1000"]       = g_rss_after_first_1000.load();
    out["rss_kb_after_last"]             = rss_end;
    out["peak_rss_kb"]                   = status_kb(s.pid, "VmHWM:");
    out["rss_growth_first_to_last_1000"] = g_rss_after_first_1000 > 0
                                               ? static_cast<double>(rss_end - g_rss_after_first_1000) /
                                                     static_cast<double>(g_rss_after_first_1000.load())
                                               : 0.0;
    if (a.hold_seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(a.hold_seconds));
    background.stop();
    out["background"] = background.report();
    // Generation of 196 frames (9.8 s at 20 fps, 50 DDIM steps), one at a time.
    std::vector<double> g;
    httplib::Client cli("127.0.0.1", s.port);
    cli.set_read_timeout(300, 0);
    long g_errors = 0;
    for (int i = 0; i < a.generate196; ++i) {
        const auto q0 = Clock::now();
        auto r        = cli.Post("/v1/generate",
                                 json{{"prompts", {{{"text", "a person walks forward"}}}}, {"seed", i}}.dump(),
                                 "application/json");
        if (!r || r->status != 200 || json::parse(r->body)["n_frames"] != 196) {
            ++g_errors;
            continue;
        }
        g.push_back(std::chrono::duration<double, std::milli>(Clock::now() - q0).count());
    }
    out["generate_196_frames"] = {{"n", g.size()},
                                  {"errors", g_errors},
                                  {"p50_ms", pct(g, 50)},
                                  {"p99_ms", pct(g, 99)},
                                  {"max_ms", g.empty() ? 0 : *std::max_element(g.begin(), g.end())}};
    auto m                     = cli.Get("/metrics");
    if (m && m->status == 200) out["server_metrics"] = json::parse(m->body);
    out["rss_kb_end"] = rss_kb(s.pid);
    ::kill(s.pid, SIGTERM);
    int status = 0;
    ::waitpid(s.pid, &status, 0);
    out["exit"] =
        WIFEXITED(status) ? json{{"code", WEXITSTATUS(status)}} : json{{"signal", WTERMSIG(status)}};
    out["crashes"] = WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
    std::printf("%s\n", out.dump(1).c_str());
    return 0;
}
