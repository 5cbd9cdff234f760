#include "serve/gated_http_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <chrono>

namespace phasefusion::serve {
using Clock = std::chrono::steady_clock;

namespace {

int to_ms(double s) {
    return static_cast<int>(s * 1000);
}

// Runs each task where it is enqueued: httplib's accept loop, whose task is only admitting the
// socket to the gate.
class InlineQueue final : public httplib::TaskQueue {
  public:
    void enqueue(std::function<void()> fn) override { fn(); }
    void shutdown() override {}
};

void address_of(int fd, bool peer, std::string& ip, int& port) {
    sockaddr_storage a{};
    socklen_t n  = sizeof a;
    const int rc = peer ? ::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &n)
                        : ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
    if (rc != 0) return;
    char text[INET6_ADDRSTRLEN] = {};
    if (a.ss_family == AF_INET) {
        const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
        ::inet_ntop(AF_INET, &v4->sin_addr, text, sizeof text);
        port = ntohs(v4->sin_port);
    } else if (a.ss_family == AF_INET6) {
        const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
        ::inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof text);
        port = ntohs(v6->sin6_port);
    }
    ip = text;
}

// One request's view of a connection: first the bytes the gate already read, then the socket,
// with a deadline for the whole body beside the wait for each read. What it reads past this
// request (a pipelined next one) goes back to the connection.
class ConnectionStream final : public httplib::Stream {
  public:
    ConnectionStream(Connection& c, const GatedServerLimits& limits)
        : c_(c),
          limits_(limits),
          deadline_(Clock::now() + std::chrono::milliseconds(to_ms(limits.body_timeout_s))) {}

    bool is_readable() const override {
        return !c_.pending.empty() || wait(POLLIN, to_ms(limits_.read_timeout_s));
    }
    bool is_writable() const override { return wait(POLLOUT, to_ms(limits_.write_timeout_s)); }

    ssize_t read(char* ptr, size_t size) override {
        if (c_.pending.empty()) {
            const auto left =
                std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - Clock::now()).count();
            if (left <= 0 ||
                !wait(POLLIN, std::min<int>(to_ms(limits_.read_timeout_s), static_cast<int>(left))))
                return -1;
            char buf[4096];
            ssize_t n;
            do n = ::recv(c_.fd, buf, sizeof buf, 0);
            while (n < 0 && errno == EINTR);
            if (n <= 0) return n;
            c_.pending.append(buf, static_cast<size_t>(n));
        }
        const size_t k = std::min(size, c_.pending.size());
        std::copy_n(c_.pending.data(), k, ptr);
        c_.pending.erase(0, k);
        return static_cast<ssize_t>(k);
    }

    ssize_t write(const char* ptr, size_t size) override {
        size_t sent = 0;
        while (sent < size) {
            if (!wait(POLLOUT, to_ms(limits_.write_timeout_s))) return -1;
            const ssize_t n = ::send(c_.fd, ptr + sent, size - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
            if (n < 0) {
                if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
                return -1;
            }
            sent += static_cast<size_t>(n);
        }
        return static_cast<ssize_t>(size);
    }

    void get_remote_ip_and_port(std::string& ip, int& port) const override {
        address_of(c_.fd, true, ip, port);
    }
    void get_local_ip_and_port(std::string& ip, int& port) const override {
        address_of(c_.fd, false, ip, port);
    }
    socket_t socket() const override { return c_.fd; }

  private:
    bool wait(short events, int timeout_ms) const {
        pollfd p{c_.fd, events, 0};
        int rc;
        do rc = ::poll(&p, 1, timeout_ms);
        while (rc < 0 && errno == EINTR);
        return rc > 0 && (p.revents & events) && !(p.revents & (POLLERR | POLLNVAL));
    }

    Connection& c_;
    const GatedServerLimits& limits_;
    const Clock::time_point deadline_;
};

}  // namespace

GatedHttpServer::GatedHttpServer(const GatedServerLimits& limits, ConnectionGate::OnAnswer on_gate_answer)
    : limits_(limits),
      pool_(std::make_unique<httplib::ThreadPool>(static_cast<size_t>(limits.workers))),
      gate_(
          limits.gate,
          [this](std::unique_ptr<Connection> c) {
              // std::function needs a copyable callable: the connection travels as a raw pointer.
              Connection* raw = c.release();
              pool_->enqueue([this, raw] { serve(std::unique_ptr<Connection>(raw)); });
          },
          std::move(on_gate_answer)) {
    new_task_queue = [] { return new InlineQueue; };
}

GatedHttpServer::~GatedHttpServer() {
    shut_down_connections();
}

void GatedHttpServer::shut_down_connections() {
    gate_.stop();
    if (pool_) {
        pool_->shutdown();
        pool_.reset();
    }
}

void GatedHttpServer::widen_backlog() {
    if (svr_sock_ != INVALID_SOCKET) (void)::listen(svr_sock_, limits_.listen_backlog);
}

bool GatedHttpServer::process_and_close_socket(socket_t sock) {
    // httplib writes a response's headers and body apart: without this, Nagle's algorithm holds
    // the body until the client's delayed ACK, 40 ms on Linux, for every small answer.
    const int one = 1;
    (void)::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    gate_.admit(sock);
    return true;
}

void GatedHttpServer::serve(std::unique_ptr<Connection> c) {
    bool closed = false;
    bool ok     = false;
    {
        ConnectionStream stream(*c, limits_);
        const bool last = c->served + 1 >= limits_.max_requests_per_connection || !is_running();
        ok              = process_request(stream, last, closed, nullptr);
        closed          = closed || last;
    }
    ++c->served;
    if (!ok || closed || !is_running())
        gate_.release(std::move(c));
    else
        gate_.park(std::move(c));
}

}  // namespace phasefusion::serve
