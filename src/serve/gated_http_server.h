#pragma once

#include <httplib.h>

#include <memory>

#include "serve/connection_gate.h"

namespace phasefusion::serve {

struct GatedServerLimits {
    GateLimits gate;
    int workers                     = 32;  // threads answering requests whose headers have come
    double read_timeout_s           = 10;  // one wait for the body's next bytes
    double body_timeout_s           = 30;  // the whole body
    double write_timeout_s          = 10;
    int max_requests_per_connection = 100;
    int listen_backlog              = 1024;
};

// httplib::Server with its connections kept in a ConnectionGate instead of a thread each: httplib
// hands every accepted socket to process_and_close_socket, which here only admits it to the gate;
// a worker pool answers the requests the gate finds whole, one at a time, through httplib's own
// request processing, and parks the connection again. So the number of idle or slow clients
// bounds nothing but the connection cap, and the pool serves only requests that are ready.
class GatedHttpServer : public httplib::Server {
  public:
    explicit GatedHttpServer(const GatedServerLimits& limits,
                             ConnectionGate::OnAnswer on_gate_answer = nullptr);
    ~GatedHttpServer() override;

    // After bind: httplib listens with a backlog of 5 (CPPHTTPLIB_LISTEN_BACKLOG, compiled into
    // Debian's library), so a burst of a few more connections than that waits a second for the
    // SYN to be sent again. listen() again on the bound socket raises it to limits.listen_backlog.
    void widen_backlog();
    // After listen_after_bind returns: closes what is parked, lets the requests being answered
    // finish, joins the workers.
    void shut_down_connections();
    int open_connections() const { return gate_.open(); }
    long refused_connections() const { return gate_.refused(); }

  private:
    bool process_and_close_socket(socket_t sock) override;
    void serve(std::unique_ptr<Connection> connection);

    const GatedServerLimits limits_;
    std::unique_ptr<httplib::ThreadPool> pool_;
    ConnectionGate gate_;
};

}  // namespace phasefusion::serve
