// The server's parts without a model or a socket listener: the job queue's order and limits, a
// stream's segments, failure and cancellation, the registry's ids, limit and reaping, and the
// connection gate's deadlines and cap.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <future>
#include <set>
#include <thread>

#include "serve/connection_gate.h"
#include "serve/fake_worker.h"
#include "serve/job_queue.h"
#include "serve/motion_stream.h"
#include "serve/stream_registry.h"

namespace phasefusion::test {
namespace {

using namespace std::chrono_literals;
using serve::JobQueue;
using serve::MotionStream;

// Written out here rather than through serve::is_stream_id, which is under test.
bool is_32_hex(const std::string& s) {
    if (s.size() != 32) return false;
    for (char c : s)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    return true;
}

// A call that must return: a deadlock is a failure here, not a hung test run.
template <class F>
bool returns_within(std::chrono::milliseconds limit, F fn) {
    auto done = std::make_shared<std::promise<void>>();
    auto fut  = done->get_future();
    std::thread([fn, done]() mutable {
        fn();
        done->set_value();
    }).detach();
    if (fut.wait_for(limit) == std::future_status::ready) return true;
    ADD_FAILURE() << "did not return within " << limit.count() << " ms (deadlock?)";
    return false;
}

// Ends the test binary when a part deadlocked: nothing after it could be trusted or joined.
#define EXPECT_RETURNS(limit, ...)                                       \
    do {                                                                 \
        if (!returns_within(limit, [&] { __VA_ARGS__; })) std::_Exit(1); \
    } while (0)

std::vector<std::unique_ptr<serve::GenerationWorker>> fake_workers(int n, std::shared_ptr<FakeBehaviour> b) {
    std::vector<std::unique_ptr<serve::GenerationWorker>> w;
    for (int i = 0; i < n; ++i) w.push_back(std::make_unique<FakeWorker>(b));
    return w;
}

// A job that holds its worker until released.
struct Gate {
    std::promise<void> open;
    std::shared_future<void> opened = open.get_future().share();
    std::promise<void> entered;
};

// --- JobQueue ----------------------------------------------------------------------------------

TEST(JobQueue, PriorityJobsRunFirstEachKindInOrder) {
    JobQueue q(fake_workers(1, std::make_shared<FakeBehaviour>()), 8);
    Gate g;
    auto entered = g.entered.get_future();
    ASSERT_EQ(q.submit([&](const serve::GenerationWorker&) {
        g.entered.set_value();
        g.opened.wait();
    }),
              JobQueue::Submitted::Accepted);
    entered.wait();
    std::mutex m;
    std::vector<std::string> order;
    auto job = [&](std::string name) {
        return [&, name](const serve::GenerationWorker&) {
            std::lock_guard lock(m);
            order.push_back(name);
        };
    };
    q.submit(job("a"));
    q.submit(job("p1"), true);
    q.submit(job("b"));
    q.submit(job("p2"), true);
    EXPECT_EQ(q.length(), 4);
    EXPECT_EQ(q.busy(), 1);
    g.open.set_value();
    q.stop();
    EXPECT_EQ(order, (std::vector<std::string>{"p1", "p2", "a", "b"}));
}

TEST(JobQueue, AFullQueueRefusesNormalJobsOnlyAndCounts) {
    JobQueue q(fake_workers(1, std::make_shared<FakeBehaviour>()), 2);
    Gate g;
    auto entered = g.entered.get_future();
    q.submit([&](const serve::GenerationWorker&) {
        g.entered.set_value();
        g.opened.wait();
    });
    entered.wait();  // the running job does not count against the capacity
    std::atomic<int> ran{0};
    auto job = [&](const serve::GenerationWorker&) { ++ran; };
    EXPECT_EQ(q.submit(job), JobQueue::Submitted::Accepted);
    EXPECT_EQ(q.submit(job), JobQueue::Submitted::Accepted);
    EXPECT_EQ(q.submit(job), JobQueue::Submitted::Full);
    EXPECT_EQ(q.submit(job), JobQueue::Submitted::Full);
    EXPECT_EQ(q.submit(job, true), JobQueue::Submitted::Accepted);  // a stream's segment
    EXPECT_EQ(q.rejected(), 2);
    g.open.set_value();
    q.stop();
    EXPECT_EQ(ran, 3);
}

TEST(JobQueue, StopRunsWhatWasQueuedThenRefuses) {
    JobQueue q(fake_workers(2, std::make_shared<FakeBehaviour>()), 16);
    std::atomic<int> ran{0};
    for (int i = 0; i < 10; ++i)
        q.submit([&](const serve::GenerationWorker&) {
            std::this_thread::sleep_for(5ms);
            ++ran;
        });
    q.stop();
    EXPECT_EQ(ran, 10);
    EXPECT_EQ(q.submit([](const serve::GenerationWorker&) {}), JobQueue::Submitted::Stopped);
    q.stop();  // idempotent
}

TEST(JobQueue, AJobThatThrowsLeavesItsWorkerServing) {
    JobQueue q(fake_workers(1, std::make_shared<FakeBehaviour>()), 4);
    std::promise<void> after;
    auto done = after.get_future();
    q.submit([](const serve::GenerationWorker&) { throw std::runtime_error("boom"); });
    q.submit([&](const serve::GenerationWorker&) { after.set_value(); });
    EXPECT_EQ(done.wait_for(10s), std::future_status::ready);
    q.stop();
    EXPECT_EQ(q.busy(), 0);
}

// --- MotionStream -------------------------------------------------------------------------------

struct StreamRig {
    std::shared_ptr<FakeBehaviour> behaviour = std::make_shared<FakeBehaviour>();
    JobQueue queue{fake_workers(1, behaviour), 4};
    std::atomic<int> failed_segments{0}, ok_segments{0};

    std::shared_ptr<MotionStream> open(serve::StreamCall call = {}) {
        if (call.text.empty()) call.text = "a person walks";
        call.segment_seconds = 2;
        call.steps           = 4;
        auto s               = std::make_shared<MotionStream>(
            "s1", call,
            [this](JobQueue::Job job) {
                return queue.submit(std::move(job), true) == JobQueue::Submitted::Accepted;
            },
            [this](double, bool ok) { ++(ok ? ok_segments : failed_segments); });
        s->start();
        return s;
    }
};

TEST(MotionStream, FramesComeInOrderAcrossSegments) {
    StreamRig rig;
    auto s = rig.open();
    std::vector<MotionStream::SentFrame> got;
    for (int tries = 0; tries < 100 && got.size() < 60; ++tries) {
        auto b = s->wait_frames(static_cast<long>(got.size()), 100, 200ms);
        ASSERT_FALSE(b.closed);
        for (auto& f : b.frames) got.push_back(f);
        s->mark_sent(static_cast<long>(got.size()));
    }
    ASSERT_GE(got.size(), 60u);  // 40 frames a segment: a second segment came
    for (size_t i = 0; i < got.size(); ++i) {
        ASSERT_EQ(got[i].index, static_cast<long>(i));
        EXPECT_EQ(got[i].segment, static_cast<int>(i / 40));
        ASSERT_EQ(got[i].joints.size(), 66u);
    }
    // The second segment continues from the last frame of the first (the fake walks on in z).
    EXPECT_NEAR(got[40].joints[2] - got[39].joints[2], 0.01, 1e-9);
    s->close("done");
}

// The deadlock of issue 28: the worker closed the stream while holding its lock.
TEST(MotionStream, AFailingSegmentClosesTheStreamWithAReason) {
    StreamRig rig;
    rig.behaviour->fail = true;
    auto s              = rig.open();
    MotionStream::Batch b;
    EXPECT_RETURNS(10s, b = s->wait_frames(0, 10, 5s));
    EXPECT_TRUE(b.closed);
    EXPECT_EQ(b.reason, "generation failed");
    EXPECT_RETURNS(5s, EXPECT_TRUE(s->closed()));
    EXPECT_RETURNS(5s, (void)s->idle_for(0s));
    EXPECT_RETURNS(5s, EXPECT_FALSE(s->set_prompt(serve::StreamCall{}).has_value()));
    EXPECT_EQ(rig.failed_segments, 1);
    // The worker is free for others.
    std::promise<void> ran;
    auto done = ran.get_future();
    rig.queue.submit([&](const serve::GenerationWorker&) { ran.set_value(); });
    EXPECT_EQ(done.wait_for(10s), std::future_status::ready);
}

TEST(MotionStream, AClosedStreamsSegmentStopsBetweenSteps) {
    StreamRig rig;
    rig.behaviour->step_time = 20ms;
    serve::StreamCall call;
    call.text = "a person walks";
    auto s    = rig.open(call);  // 4 steps of 20 ms
    while (rig.behaviour->steps_run == 0) std::this_thread::sleep_for(1ms);
    s->close("deleted");
    // Wait for the worker to be free again, then count the steps it ran.
    std::promise<void> ran;
    auto done = ran.get_future();
    rig.queue.submit([&](const serve::GenerationWorker&) { ran.set_value(); });
    ASSERT_EQ(done.wait_for(10s), std::future_status::ready);
    EXPECT_LT(rig.behaviour->steps_run, 4) << "the segment ran to its end after the stream closed";
    EXPECT_EQ(rig.failed_segments, 0);  // a cancellation is not a failure
}

TEST(MotionStream, ANewPromptStartsANewSegmentNearTheLastFrameSent) {
    StreamRig rig;
    auto s = rig.open();
    auto b = s->wait_frames(0, 200, 5s);
    ASSERT_FALSE(b.frames.empty());
    s->mark_sent(10);
    serve::StreamCall p;
    p.text       = "a person jumps";
    p.has_seed   = true;
    p.seed       = 4;
    const auto a = s->set_prompt(p);
    ASSERT_TRUE(a.has_value());
    // At most kPromptLeadSeconds past the last frame sent.
    EXPECT_LE(a->start, 10 + 2 * 20);
    EXPECT_GE(a->start, 10);
    std::vector<MotionStream::SentFrame> frames;
    for (int tries = 0; tries < 100; ++tries) {
        auto more = s->wait_frames(a->start, 10, 200ms);
        if (!more.frames.empty() && more.frames.front().index == a->start) {
            frames = more.frames;
            break;
        }
    }
    ASSERT_FALSE(frames.empty());
    EXPECT_EQ(*frames.front().text, "a person jumps");
    EXPECT_EQ(frames.front().segment, a->segment);
    s->close("done");
}

// --- StreamRegistry -----------------------------------------------------------------------------

TEST(StreamRegistry, IdsAre128BitHexAndDistinct) {
    std::set<std::string> seen;
    for (int i = 0; i < 10000; ++i) {
        const std::string id = serve::new_stream_id();
        ASSERT_TRUE(is_32_hex(id)) << id;
        seen.insert(id);
    }
    EXPECT_EQ(seen.size(), 10000u);
    // Every hex digit appears in every position somewhere: not a counter or a short seed's output.
    for (size_t pos = 0; pos < 32; ++pos) {
        std::set<char> digits;
        for (const auto& id : seen) digits.insert(id[pos]);
        EXPECT_EQ(digits.size(), 16u) << "position " << pos;
    }
    EXPECT_TRUE(serve::is_stream_id(*seen.begin()));
    EXPECT_FALSE(serve::is_stream_id("0123456789abcdef"));
    EXPECT_FALSE(serve::is_stream_id(std::string(32, 'g')));
    EXPECT_FALSE(serve::is_stream_id(std::string(32, 'A')));
}

struct RegistryRig {
    std::shared_ptr<FakeBehaviour> behaviour = std::make_shared<FakeBehaviour>();
    JobQueue queue{fake_workers(1, behaviour), 4};
    serve::ServeLimits limits = [] {
        serve::ServeLimits l;
        l.max_streams           = 2;
        l.stream_idle_timeout_s = 0.3;
        return l;
    }();
    serve::StreamRegistry registry{[this](JobQueue::Job job) {
                                       return queue.submit(std::move(job), true) ==
                                              JobQueue::Submitted::Accepted;
                                   },
                                   nullptr, limits, 20ms};
};

serve::StreamCall walk() {
    serve::StreamCall c;
    c.text  = "a person walks";
    c.steps = 1;
    return c;
}

TEST(StreamRegistry, AtMostMaxStreamsAndRemoveFreesASlot) {
    RegistryRig rig;
    auto a = rig.registry.open(walk());
    auto b = rig.registry.open(walk());
    ASSERT_TRUE(a && b);
    EXPECT_NE(a->id(), b->id());
    EXPECT_TRUE(serve::is_stream_id(a->id()));
    EXPECT_EQ(rig.registry.open(walk()), nullptr);
    EXPECT_EQ(rig.registry.find(a->id()), a);
    auto removed = rig.registry.remove(a->id(), "deleted");
    ASSERT_EQ(removed, a);
    EXPECT_TRUE(a->closed());
    EXPECT_EQ(rig.registry.find(a->id()), nullptr);
    EXPECT_EQ(rig.registry.remove(a->id(), "again"), nullptr);
    EXPECT_NE(rig.registry.open(walk()), nullptr);
    EXPECT_EQ(rig.registry.size(), 2);
}

TEST(StreamRegistry, IdleAndFailedStreamsAreReaped) {
    RegistryRig rig;
    auto read = rig.registry.open(walk());
    ASSERT_TRUE(read);
    ASSERT_TRUE(read->attach());  // a reader: never idle
    auto idle = rig.registry.open(walk());
    ASSERT_TRUE(idle);
    std::this_thread::sleep_for(1s);
    EXPECT_EQ(rig.registry.find(idle->id()), nullptr);
    EXPECT_TRUE(idle->closed());
    EXPECT_EQ(rig.registry.find(read->id()), read);
    read->detach();
    rig.behaviour->fail = true;
    read->attach();
    auto failing = rig.registry.open(walk());
    ASSERT_TRUE(failing);
    EXPECT_RETURNS(10s, (void)failing->wait_frames(0, 1, 5s));
    std::this_thread::sleep_for(300ms);
    EXPECT_EQ(rig.registry.find(failing->id()), nullptr) << "a failed stream stays registered";
}

// --- ConnectionGate -----------------------------------------------------------------------------

struct GateRig {
    serve::GateLimits limits = [] {
        serve::GateLimits l;
        l.max_connections        = 3;
        l.request_read_timeout_s = 0.3;
        l.idle_timeout_s         = 0.3;
        l.max_header_bytes       = 1024;
        l.max_body_bytes         = 4096;
        return l;
    }();
    std::mutex m;
    std::condition_variable cv;
    std::vector<std::unique_ptr<serve::Connection>> dispatched;
    std::vector<int> answered;  // statuses the gate answered itself
    serve::ConnectionGate gate{limits,
                               [this](std::unique_ptr<serve::Connection> c) {
                                   std::lock_guard lock(m);
                                   dispatched.push_back(std::move(c));
                                   cv.notify_all();
                               },
                               [this](int status) {
                                   std::lock_guard lock(m);
                                   answered.push_back(status);
                               }};

    // The client's end of a new connection admitted to the gate.
    int connect() {
        int sv[2];
        EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
        gate.admit(sv[0]);
        return sv[1];
    }
    bool wait_dispatched(size_t n, std::chrono::milliseconds limit = 5s) {
        std::unique_lock lock(m);
        return cv.wait_for(lock, limit, [&] { return dispatched.size() >= n; });
    }
};

// What the client reads until the gate closes its end (or 5 s pass).
std::string read_all(int fd) {
    timeval tv{5, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    std::string out;
    char buf[512];
    ssize_t n;
    while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) out.append(buf, static_cast<size_t>(n));
    return out;
}

void send_text(int fd, const std::string& s) {
    ASSERT_EQ(::send(fd, s.data(), s.size(), MSG_NOSIGNAL), static_cast<ssize_t>(s.size()));
}

TEST(ConnectionGate, HeadersThatComeAByteAtATimeAreDispatchedOnceWhole) {
    GateRig rig;
    const int c            = rig.connect();
    const std::string head = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r";
    for (char ch : head) {
        send_text(c, std::string(1, ch));
        std::this_thread::sleep_for(2ms);
    }
    EXPECT_FALSE(rig.wait_dispatched(1, 100ms)) << "dispatched before the headers ended";
    send_text(c, "\nGET /next");  // the end of the headers, and a pipelined request's start
    ASSERT_TRUE(rig.wait_dispatched(1));
    std::lock_guard lock(rig.m);
    ASSERT_EQ(rig.dispatched.size(), 1u);
    EXPECT_EQ(rig.dispatched[0]->pending, head + "\nGET /next");
    ::close(c);
}

TEST(ConnectionGate, ASlowBodyWaitsInTheGateToo) {
    GateRig rig;
    const int c = rig.connect();
    send_text(c, "POST /v1/generate HTTP/1.1\r\nContent-Length: 10\r\n\r\n12345");
    EXPECT_FALSE(rig.wait_dispatched(1, 100ms)) << "dispatched before the body came";
    send_text(c, "67890");
    ASSERT_TRUE(rig.wait_dispatched(1));
    std::lock_guard lock(rig.m);
    EXPECT_EQ(rig.dispatched[0]->pending,
              "POST /v1/generate HTTP/1.1\r\nContent-Length: 10\r\n\r\n1234567890");
    ::close(c);
}

TEST(ConnectionGate, ExpectContinueIsAnsweredAndTheHeaderDropped) {
    GateRig rig;
    const int c = rig.connect();
    send_text(c, "POST / HTTP/1.1\r\nExpect: 100-continue\r\nContent-Length: 3\r\n\r\n");
    char buf[64] = {};
    timeval tv{5, 0};
    ::setsockopt(c, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    const ssize_t n = ::recv(c, buf, sizeof buf - 1, 0);
    EXPECT_EQ(std::string(buf, n > 0 ? static_cast<size_t>(n) : 0), "HTTP/1.1 100 Continue\r\n\r\n");
    send_text(c, "abc");
    ASSERT_TRUE(rig.wait_dispatched(1));
    std::lock_guard lock(rig.m);
    EXPECT_EQ(rig.dispatched[0]->pending, "POST / HTTP/1.1\r\nContent-Length: 3\r\n\r\nabc");
    ::close(c);
}

TEST(ConnectionGate, ABodyOverTheLimitOrChunkedGoesOnAtItsHeaders) {
    GateRig rig;
    const int big = rig.connect();
    send_text(big, "POST / HTTP/1.1\r\nContent-Length: 999999\r\n\r\n");  // httplib answers 413
    ASSERT_TRUE(rig.wait_dispatched(1));
    const int chunked = rig.connect();
    send_text(chunked, "POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n");
    ASSERT_TRUE(rig.wait_dispatched(2));
    ::close(big);
    ::close(chunked);
}

TEST(ConnectionGate, HeadersPastTheirDeadlineGet408) {
    GateRig rig;
    const int c = rig.connect();
    send_text(c, "GET /healthz HTTP/1.1\r\nHost:");
    const std::string answer = read_all(c);
    EXPECT_EQ(answer.rfind("HTTP/1.1 408", 0), 0u) << answer;
    EXPECT_NE(answer.find("\"request_timeout\""), std::string::npos) << answer;
    std::lock_guard lock(rig.m);
    EXPECT_TRUE(rig.dispatched.empty());
    EXPECT_EQ(rig.answered, std::vector<int>{408});
    EXPECT_EQ(rig.gate.open(), 0);
    ::close(c);
}

TEST(ConnectionGate, OversizedHeadersGet431) {
    GateRig rig;
    const int c = rig.connect();
    send_text(c, "GET / HTTP/1.1\r\nX: " + std::string(2000, 'a'));
    const std::string answer = read_all(c);
    EXPECT_EQ(answer.rfind("HTTP/1.1 431", 0), 0u) << answer;
    ::close(c);
}

TEST(ConnectionGate, AnIdleParkedConnectionIsClosedSilently) {
    GateRig rig;
    const int c = rig.connect();
    send_text(c, "GET / HTTP/1.1\r\n\r\n");
    ASSERT_TRUE(rig.wait_dispatched(1));
    std::unique_ptr<serve::Connection> conn;
    {
        std::lock_guard lock(rig.m);
        conn = std::move(rig.dispatched[0]);
    }
    conn->pending.clear();  // answered; kept alive with nothing pending
    rig.gate.park(std::move(conn));
    EXPECT_EQ(rig.gate.open(), 1);
    EXPECT_EQ(read_all(c), "");  // closed after idle_timeout_s, no answer
    EXPECT_EQ(rig.gate.open(), 0);
    ::close(c);
}

TEST(ConnectionGate, BeyondTheCapIs503AndReleaseFreesASlot) {
    GateRig rig;
    std::vector<int> clients;
    for (int i = 0; i < 3; ++i) clients.push_back(rig.connect());
    EXPECT_EQ(rig.gate.open(), 3);
    const int extra          = rig.connect();
    const std::string answer = read_all(extra);
    EXPECT_EQ(answer.rfind("HTTP/1.1 503", 0), 0u) << answer;
    EXPECT_EQ(rig.gate.refused(), 1);
    send_text(clients[0], "GET / HTTP/1.1\r\n\r\n");
    ASSERT_TRUE(rig.wait_dispatched(1));
    {
        std::lock_guard lock(rig.m);
        rig.gate.release(std::move(rig.dispatched[0]));
    }
    EXPECT_EQ(rig.gate.open(), 2);
    const int again = rig.connect();
    EXPECT_EQ(rig.gate.open(), 3);
    for (int c : clients) ::close(c);
    ::close(extra);
    ::close(again);
}

}  // namespace
}  // namespace phasefusion::test
