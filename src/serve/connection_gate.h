#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace phasefusion::serve {

// A client connection between requests: its socket and what was read from it but not yet parsed
// (the next request's headers, or the start of them).
struct Connection {
    int fd = -1;
    std::string pending;
    int served = 0;  // requests answered on it
    ~Connection();   // closes fd
};

struct GateLimits {
    int max_connections           = 512;  // open at once, parked or served; beyond: 503 and closed
    double request_read_timeout_s = 10;   // from the first byte of a request to the end of its body
    double idle_timeout_s         = 5;    // a kept-alive connection with no new request
    size_t max_header_bytes       = 16 * 1024;
    size_t max_body_bytes         = 64 * 1024;  // a longer one is dispatched at once (and refused, 413)
};

// Where connections wait while no request of theirs is ready: one thread polls all of them, so
// that an idle keep-alive connection or a client sending its request a byte at a time holds no
// worker. A connection whose request has all come (headers and Content-Length body) is handed to
// `dispatch` (a worker then answers it and parks it again, or drops it). A request that takes
// longer than request_read_timeout_s from its first byte gets 408, headers over max_header_bytes 431;
// idle connections are closed after idle_timeout_s.
class ConnectionGate {
  public:
    using Dispatch = std::function<void(std::unique_ptr<Connection>)>;
    // Each status the gate answers itself (408, 431, 503), for the server's counters.
    using OnAnswer = std::function<void(int status)>;

    ConnectionGate(const GateLimits& limits, Dispatch dispatch, OnAnswer on_answer = nullptr);
    ~ConnectionGate();  // stop()
    ConnectionGate(const ConnectionGate&)            = delete;
    ConnectionGate& operator=(const ConnectionGate&) = delete;

    // A new connection (the gate owns fd from here on).
    void admit(int fd);
    // A connection a worker has answered and keeps alive.
    void park(std::unique_ptr<Connection> connection);
    // A connection a worker is done with (closed): it no longer counts against the cap.
    void release(std::unique_ptr<Connection> connection);
    // Closes every parked connection and refuses new ones. Idempotent.
    void stop();

    int open() const;  // parked + served
    long refused() const;

  private:
    struct Parked {
        std::unique_ptr<Connection> connection;
        std::chrono::steady_clock::time_point deadline;
        bool in_request = false;  // some of the next request's bytes have come
    };
    void run();
    void wake();
    void forget(int n);  // n connections closed
    // Reads what is there; true when the connection is to be dispatched or dropped (with `status`
    // written, when not 0).
    enum class Step { Wait, Ready, Drop };
    Step read_some(Parked& p, int& status);
    // Where the headers' closing blank line starts; npos while they have not all come.
    static size_t headers_end(const std::string& bytes);
    // Its headers and its body (Content-Length) have all come; answers Expect: 100-continue.
    bool request_ready(Connection& c) const;

    const GateLimits limits_;
    Dispatch dispatch_;
    OnAnswer on_answer_;
    mutable std::mutex mutex_;
    std::vector<Parked> incoming_;  // admitted or parked since the poller last looked
    int open_       = 0;
    long refused_   = 0;
    bool stopping_  = false;
    int wake_fd_[2] = {-1, -1};
    std::thread poller_;
};

// A complete HTTP response with a JSON error body, for the statuses the gate answers itself.
std::string gate_response(int status, const std::string& message);

}  // namespace phasefusion::serve
