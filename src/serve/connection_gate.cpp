#include "serve/connection_gate.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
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

ConnectionGate::ConnectionGate(const GateLimits& limits, Dispatch dispatch)
    : limits_(limits), dispatch_(std::move(dispatch)) {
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
        send_and_close(fd, gate_response(503, stopping ? "the server is stopping"
                                                       : fmt::format("{} connections are open; retry later",
                                                                     limits_.max_connections)));
        return;  // ~Connection closes it
    }
    ++open_;
    // A new connection has its headers' time from the start: it has no idle time to spend.
    incoming_.push_back({std::move(c), Clock::now() + seconds(limits_.header_timeout_s), true});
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
    const auto limit   = started ? limits_.header_timeout_s : limits_.idle_timeout_s;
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

bool ConnectionGate::has_whole_headers(const std::string& bytes) {
    // Blank lines before a request line are allowed (RFC 9112 2.2); the end of the headers is the
    // first empty line after some text.
    const size_t start = bytes.find_first_not_of("\r\n");
    return start != std::string::npos && bytes.find("\r\n\r\n", start) != std::string::npos;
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
            p.deadline   = Clock::now() + seconds(limits_.header_timeout_s);
        }
        p.connection->pending.append(buf, static_cast<size_t>(n));
        if (has_whole_headers(p.connection->pending)) return Step::Ready;
        if (p.connection->pending.size() > limits_.max_header_bytes) {
            status = 431;
            return Step::Drop;
        }
    }
    return has_whole_headers(p.connection->pending) ? Step::Ready : Step::Wait;
}

void ConnectionGate::run() {
    std::vector<Parked> parked;
    std::vector<pollfd> fds;
    for (;;) {
        {
            std::lock_guard lock(mutex_);
            if (stopping_) break;
            for (auto& p : incoming_) parked.push_back(std::move(p));
            incoming_.clear();
        }
        // A parked connection may already hold a whole request (pipelined behind the last one).
        std::vector<std::unique_ptr<Connection>> ready, dropped;
        std::vector<std::pair<std::unique_ptr<Connection>, int>> answered;
        const auto now = Clock::now();
        auto next      = now + std::chrono::seconds(1);
        fds.assign(1, pollfd{wake_fd_[0], POLLIN, 0});
        std::vector<Parked> waiting;
        for (auto& p : parked) {
            if (has_whole_headers(p.connection->pending)) {
                ready.push_back(std::move(p.connection));
            } else if (now >= p.deadline) {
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
                status, status == 408 ? "the request's headers took too long" : "the request's headers are too large");
            forget(1);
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
