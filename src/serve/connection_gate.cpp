#include "serve/connection_gate.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

#include "core/error.h"
#include "serve/http_error.h"

namespace phasefusion::serve {
using Clock = std::chrono::steady_clock;

namespace {

Clock::duration seconds(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

const char* reason_of(int status) {
    switch (status) {
        case 408:
            return "Request Timeout";
        case 431:
            return "Request Header Fields Too Large";
        case 503:
            return "Service Unavailable";
        default:
            return "Bad Request";
    }
}

// Best effort and never blocking: the client may have stopped reading.
void send_and_close(int fd, const std::string& bytes) {
    (void)::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    ::shutdown(fd, SHUT_RDWR);
}

}  // namespace

Connection::~Connection() {
    if (fd >= 0) ::close(fd);
}

std::string gate_response(int status, const std::string& message) {
    const std::string body = error_body(status, default_error_code(status), message);
    return fmt::format(
        "HTTP/1.1 {} {}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: "
        "close\r\n\r\n{}",
        status, reason_of(status), body.size(), body);
}

ConnectionGate::ConnectionGate(const GateLimits& limits, Dispatch dispatch, OnAnswer on_answer)
    : limits_(limits), dispatch_(std::move(dispatch)), on_answer_(std::move(on_answer)) {
    PF_CHECK(::pipe2(wake_fd_, O_CLOEXEC | O_NONBLOCK) == 0, "pipe2: {}", std::strerror(errno));
    poller_ = std::thread([this] { run(); });
}

ConnectionGate::~ConnectionGate() {
    stop();
    for (int fd : wake_fd_)
        if (fd >= 0) ::close(fd);
}

void ConnectionGate::admit(int fd) {
    auto c = std::make_unique<Connection>();
    c->fd  = fd;
    std::unique_lock lock(mutex_);
    if (stopping_ || open_ >= limits_.max_connections) {
        ++refused_;
        const bool stopping = stopping_;
        lock.unlock();
        if (on_answer_) on_answer_(503);
        send_and_close(fd, gate_response(503, stopping ? "the server is stopping"
                                                       : fmt::format("{} connections are open; retry later",
                                                                     limits_.max_connections)));
        return;  // ~Connection closes it
    }
    ++open_;
    // A new connection has its headers' time from the start: it has no idle time to spend.
    incoming_.push_back({std::move(c), Clock::now() + seconds(limits_.request_read_timeout_s), true});
    lock.unlock();
    wake();
}

void ConnectionGate::park(std::unique_ptr<Connection> c) {
    std::unique_lock lock(mutex_);
    if (stopping_) {
        --open_;
        return;
    }
    const bool started = !c->pending.empty();
    const auto limit   = started ? limits_.request_read_timeout_s : limits_.idle_timeout_s;
    incoming_.push_back({std::move(c), Clock::now() + seconds(limit), started});
    lock.unlock();
    wake();
}

void ConnectionGate::release(std::unique_ptr<Connection> c) {
    forget(1);
    c.reset();
}

void ConnectionGate::forget(int n) {
    std::lock_guard lock(mutex_);
    open_ -= n;
}

void ConnectionGate::stop() {
    {
        std::lock_guard lock(mutex_);
        if (stopping_) return;
        stopping_ = true;
    }
    wake();
    if (poller_.joinable()) poller_.join();
}

int ConnectionGate::open() const {
    std::lock_guard lock(mutex_);
    return open_;
}

long ConnectionGate::refused() const {
    std::lock_guard lock(mutex_);
    return refused_;
}

void ConnectionGate::wake() {
    const char b = 1;
    (void)!::write(wake_fd_[1], &b, 1);
}

namespace {

std::string lowercase(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

std::string trimmed(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

}  // namespace

size_t ConnectionGate::headers_end(const std::string& bytes) {
    // Blank lines before a request line are allowed (RFC 9112 2.2); the end of the headers is the
    // first empty line after some text.
    const size_t start = bytes.find_first_not_of("\r\n");
    return start == std::string::npos ? std::string::npos : bytes.find("\r\n\r\n", start);
}

bool ConnectionGate::request_ready(Connection& c) const {
    std::string& b   = c.pending;
    const size_t end = headers_end(b);
    if (end == std::string::npos) return false;
    const size_t start = b.find_first_not_of("\r\n");
    // The body's length, so that a slow body waits here too and not in a worker.
    size_t length       = 0;
    size_t expect_begin = std::string::npos, expect_end = 0;
    for (size_t line = b.find("\r\n", start) + 2; line < end + 2;) {
        const size_t next      = b.find("\r\n", line);
        const std::string text = b.substr(line, next - line);
        const size_t colon     = text.find(':');
        if (colon != std::string::npos) {
            const std::string name  = lowercase(trimmed(text.substr(0, colon)));
            const std::string value = trimmed(text.substr(colon + 1));
            if (name == "content-length") {
                if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos ||
                    value.size() > 12)
                    return true;  // httplib answers 400
                length = std::stoull(value);
            } else if (name == "transfer-encoding") {
                return true;  // chunked: read by the worker, within its body deadline
            } else if (name == "expect" && lowercase(value) == "100-continue") {
                expect_begin = line;
                expect_end   = next + 2;
            }
        }
        line = next + 2;
    }
    if (length > limits_.max_body_bytes) return true;  // httplib answers 413 without reading it
    if (b.size() >= end + 4 + length) return true;
    if (expect_begin != std::string::npos) {
        // The client waits for leave to send its body: the gate gives it (the request goes on
        // without the header, so that httplib does not answer it a second time).
        b.erase(expect_begin, expect_end - expect_begin);
        static const std::string kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
        (void)::send(c.fd, kContinue.data(), kContinue.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    }
    return false;
}

ConnectionGate::Step ConnectionGate::read_some(Parked& p, int& status) {
    char buf[4096];
    for (;;) {
        const ssize_t n = ::recv(p.connection->fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n == 0) return Step::Drop;  // the client hung up
        if (n < 0) {
            if (errno == EINTR) continue;
            if (errno == EAGAIN || errno == EWOULDBLOCK) break;
            return Step::Drop;
        }
        if (!p.in_request) {
            p.in_request = true;
            p.deadline   = Clock::now() + seconds(limits_.request_read_timeout_s);
        }
        p.connection->pending.append(buf, static_cast<size_t>(n));
        if (request_ready(*p.connection)) return Step::Ready;
        if (headers_end(p.connection->pending) == std::string::npos &&
            p.connection->pending.size() > limits_.max_header_bytes) {
            status = 431;
            return Step::Drop;
        }
    }
    return request_ready(*p.connection) ? Step::Ready : Step::Wait;
}

void ConnectionGate::run() {
    std::vector<Parked> parked;
    std::vector<pollfd> fds;
    for (;;) {
        std::vector<Parked> arrived;
        {
            std::lock_guard lock(mutex_);
            if (stopping_) break;
            arrived.swap(incoming_);
        }
        std::vector<std::unique_ptr<Connection>> ready, dropped;
        std::vector<std::pair<std::unique_ptr<Connection>, int>> answered;
        // One that comes back may already hold a whole request (pipelined behind the last one);
        // after this, only what read_some reads can complete one.
        for (auto& p : arrived) {
            if (request_ready(*p.connection))
                ready.push_back(std::move(p.connection));
            else
                parked.push_back(std::move(p));
        }
        const auto now = Clock::now();
        auto next      = now + std::chrono::seconds(1);
        fds.assign(1, pollfd{wake_fd_[0], POLLIN, 0});
        std::vector<Parked> waiting;
        for (auto& p : parked) {
            if (now >= p.deadline) {
                if (p.in_request)
                    answered.emplace_back(std::move(p.connection), 408);
                else
                    dropped.push_back(std::move(p.connection));
            } else {
                next = std::min(next, p.deadline);
                fds.push_back(pollfd{p.connection->fd, POLLIN, 0});
                waiting.push_back(std::move(p));
            }
        }
        parked.swap(waiting);
        const int timeout_ms = static_cast<int>(std::clamp<long>(
            std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count() + 1, 1, 1000));
        if (ready.empty() && answered.empty() && dropped.empty()) {
            if (::poll(fds.data(), fds.size(), timeout_ms) < 0 && errno != EINTR) break;
        } else {
            (void)::poll(fds.data(), fds.size(), 0);
        }
        if (fds[0].revents & POLLIN) {
            char drain[256];
            while (::read(wake_fd_[0], drain, sizeof drain) > 0) {
            }
        }
        waiting.clear();
        for (size_t i = 0; i < parked.size(); ++i) {
            Parked& p = parked[i];
            if (!(fds[i + 1].revents & (POLLIN | POLLHUP | POLLERR))) {
                waiting.push_back(std::move(p));
                continue;
            }
            int status = 0;
            switch (read_some(p, status)) {
                case Step::Ready:
                    ready.push_back(std::move(p.connection));
                    break;
                case Step::Drop:
                    if (status)
                        answered.emplace_back(std::move(p.connection), status);
                    else
                        dropped.push_back(std::move(p.connection));
                    break;
                case Step::Wait:
                    waiting.push_back(std::move(p));
                    break;
            }
        }
        parked.swap(waiting);
        // Uncounted before the client can see the close, so that open() never lags behind it.
        for (auto& [c, status] : answered) {
            const std::string bytes = gate_response(
                status, status == 408 ? "the request (headers and body) did not all come in time"
                                      : "the request's headers are too large");
            forget(1);
            if (on_answer_) on_answer_(status);
            send_and_close(c->fd, bytes);
        }
        forget(static_cast<int>(dropped.size()));
        dropped.clear();
        for (auto& c : ready) dispatch_(std::move(c));
    }
    // Stopping: whatever waits here is closed (a connection in a worker is closed when it parks).
    std::lock_guard lock(mutex_);
    for (auto& p : incoming_) parked.push_back(std::move(p));
    incoming_.clear();
    open_ -= static_cast<int>(parked.size());
    parked.clear();
}

}  // namespace phasefusion::serve
