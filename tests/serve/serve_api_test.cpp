// `phasefusion serve` end to end: every route and limit against a server on a free loopback port,
// started as a child process with the bundled model (few DDIM steps, so each generation is short).
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>

#include <atomic>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "cli/cli_run.h"
#include "serve/server_process.h"
#include "serve/sse_events.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kJson = "application/json";

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// The error body every 4xx and 5xx answer has; its code.
std::string error_code(const httplib::Result& r) {
    if (!r) return "no answer";
    const json j = json::parse(r->body, nullptr, false);
    if (!j.is_object() || !j.contains("error")) return "not an error body: " + r->body.substr(0, 200);
    EXPECT_EQ(j["error"]["status"], r->status);
    EXPECT_FALSE(j["error"]["message"].get<std::string>().empty());
    return j["error"]["code"];
}

std::string message_of(const httplib::Result& r) {
    const json j = json::parse(r->body, nullptr, false);
    return j.is_object() && j.contains("error") ? j["error"]["message"].get<std::string>() : r->body;
}

class ServeApi : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        web_ = std::make_unique<TempDir>();
        fs::create_directories(*web_ / "web" / "js");
        std::ofstream(*web_ / "web" / "index.html") << "<!doctype html><title>viewer</title>";
        std::ofstream(*web_ / "web" / "js" / "app.js") << "console.log(1);";
        std::ofstream(*web_ / "secret.txt") << "outside the web folder";
        fs::create_symlink(*web_ / "secret.txt", *web_ / "web" / "link.txt");
        server_ = std::make_unique<ServerProcess>(
            bundled_model(),
            std::vector<std::string>{"--web-dir", (*web_ / "web").string(), "--workers", "2"});
    }
    static void TearDownTestSuite() {
        server_.reset();
        web_.reset();
    }
    void SetUp() override { ASSERT_TRUE(server_ && server_->started()); }

    static httplib::Result post(const std::string& path, const std::string& body,
                                const httplib::Headers& h = {}) {
        return server_->client()->Post(path.c_str(), h, body, kJson);
    }

    static std::unique_ptr<TempDir> web_;
    static std::unique_ptr<ServerProcess> server_;
};
std::unique_ptr<TempDir> ServeApi::web_;
std::unique_ptr<ServerProcess> ServeApi::server_;

TEST_F(ServeApi, HealthzAndModel) {
    auto c = server_->client();
    auto h = c->Get("/healthz");
    ASSERT_TRUE(h);
    EXPECT_EQ(h->status, 200);
    EXPECT_EQ(json::parse(h->body)["status"], "ok");
    auto m = c->Get("/v1/model");
    ASSERT_TRUE(m);
    ASSERT_EQ(m->status, 200);
    EXPECT_EQ(m->get_header_value("Content-Type"), kJson);
    const json j = json::parse(m->body);
    EXPECT_EQ(j["fps"], 20);
    EXPECT_EQ(j["skeleton"]["joints"].size(), 22u);
    EXPECT_GT(j["vocabulary"].size(), 100u);
    EXPECT_EQ(j["limits"]["max_prompts"], 16);
    EXPECT_EQ(j["limits"]["max_body_bytes"], 65536);
    EXPECT_EQ(j["sha256"].get<std::string>().size(), 64u);
}

TEST_F(ServeApi, GenerateAnswersJointsInMetres) {
    auto r = post("/v1/generate",
                  R"({"prompts": [{"text": "a person walks forward", "seconds": 2},
                                  {"text": "a person jumps", "frames": 30}], "seed": 3, "steps": 2})");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body.substr(0, 300);
    const json j = json::parse(r->body);
    ASSERT_EQ(j["joints"].size(), 70u);  // 2 s at 20 fps + 30 frames
    EXPECT_EQ(j["n_frames"], 70);
    EXPECT_EQ(j["units"], "m");
    for (const auto& frame : j["joints"]) {
        ASSERT_EQ(frame.size(), 22u);
        for (const auto& p : frame) ASSERT_EQ(p.size(), 3u);
    }
    // A person walking, not zeros or noise: the pelvis at hip height, a foot (ankles 7, 8, toes
    // 10, 11) near the floor in every frame, steps a walk can make, and ground covered forward.
    auto at = [&](int t, int joint) {
        const auto& p = j["joints"][static_cast<size_t>(t)][static_cast<size_t>(joint)];
        return std::array<double, 3>{p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
    };
    for (int t = 0; t < 40; ++t) {
        EXPECT_GT(at(t, 0)[1], 0.7) << "frame " << t;
        EXPECT_LT(at(t, 0)[1], 1.1) << "frame " << t;
        double lowest = 10;
        for (int foot : {7, 8, 10, 11}) lowest = std::min(lowest, at(t, foot)[1]);
        EXPECT_GT(lowest, -0.02) << "frame " << t;
        EXPECT_LT(lowest, 0.1) << "frame " << t;
        if (t > 0) {
            const auto a = at(t - 1, 0), b = at(t, 0);
            EXPECT_LT(std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]), 0.15) << "frame " << t;
        }
    }
    const auto start = at(0, 0), end = at(39, 0);
    EXPECT_GT(std::hypot(end[0] - start[0], end[2] - start[2]), 0.5) << "the walk does not travel";
    EXPECT_EQ(j["segments"].size(), 2u);
    EXPECT_EQ(j["segments"][1]["start_frame"], 40);
    EXPECT_EQ(r->get_header_value("X-Phasefusion-Frames"), "70");
}

// The same request and seed give the same bytes as `generate`, in every format.
TEST_F(ServeApi, SameBytesAsTheCli) {
    TempDir out;
    const std::string body =
        R"({"prompts": [{"text": "a person walks forward", "seconds": 1.5},
                        {"text": "a person waves", "seconds": 1, "mix": {"text": "a person jumps", "weight": 0.3}}],
            "seed": 11, "steps": 2, "fps": 30, "tempo": 1.2, "guidance": 3})";
    struct Case {
        std::string ext;
        httplib::Headers headers;
        std::string body_format;
    };
    for (const Case& c :
         {Case{"json", {}, ""}, Case{"bvh", {{"Accept", "application/x-bvh"}}, ""}, Case{"npy", {}, "npy"},
          Case{"glb", {{"Accept", "model/gltf-binary"}}, ""}, Case{"glb", {}, "glb"}}) {
        std::string b = body;
        if (!c.body_format.empty()) b.insert(b.rfind('}'), ", \"format\": \"" + c.body_format + "\"");
        auto r = post("/v1/generate", b, c.headers);
        ASSERT_TRUE(r);
        ASSERT_EQ(r->status, 200) << c.ext << ": " << r->body.substr(0, 300);
        const fs::path file = out / ("cli." + c.ext);
        RunResult cli       = run({"generate",      "a person walks forward",
                                   "--seconds",     "1.5",
                                   "--then",        "a person waves",
                                   "--seconds",     "1",
                                   "--mix",         "a person jumps",
                                   "--mix-weight",  "0.3",
                                   "--seed",        "11",
                                   "--steps",       "2",
                                   "--fps",         "30",
                                   "--tempo",       "1.2",
                                   "--guidance",    "3",
                                   "--model",       bundled_model().string(),
                                   "--no-progress", "-o",
                                   file.string()},
                                  120);
        ASSERT_EQ(cli.exit_code, 0) << cli.describe();
        const std::string expected = read_file(file);
        EXPECT_EQ(r->body.size(), expected.size()) << c.ext;
        EXPECT_TRUE(r->body == expected) << c.ext << ": the server's bytes differ from the CLI's";
    }
}

TEST_F(ServeApi, NpyByFormatAndDefaultLength) {
    auto r =
        post("/v1/generate", R"({"prompts": [{"text": "a person walks"}], "steps": 1, "format": "npy"})");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body.substr(0, 300);
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/x-npy");
    ASSERT_GT(r->body.size(), 128u);
    EXPECT_EQ(r->body.substr(0, 6), "\x93NUMPY");
    // No length: 9.8 s, 196 frames of 263 features, as `generate` without --seconds.
    EXPECT_NE(r->body.find("'shape': (196, 263)"), std::string::npos) << r->body.substr(0, 128);
    EXPECT_EQ(r->get_header_value("X-Phasefusion-Frames"), "196");
}

TEST_F(ServeApi, MalformedBodiesAreClearErrors) {
    struct Case {
        std::string body, code, needle;
    };
    const std::vector<Case> cases = {
        {"{not json", "bad_json", "not JSON"},
        {"[1, 2]", "bad_json", "object"},
        {"", "bad_json", "not JSON"},
        {R"({"prompts": "walk"})", "bad_request", "prompts"},
        {R"({})", "bad_request", "prompts"},
        {R"({"prompts": []})", "bad_request", "prompts"},
        {R"({"prompts": [{"text": "a person walks", "seconds": "2"}]})", "bad_request", "prompts[0].seconds"},
        {R"({"prompts": [{"text": 5}]})", "bad_request", "prompts[0].text"},
        {R"({"prompts": [{"text": "a person walks"}], "colour": "red"})", "bad_request", "colour"},
        {R"({"prompts": [{"text": "a person walks", "speed": 2}]})", "bad_request", "speed"},
        {R"({"prompts": [{"text": "a person walks", "seconds": 61}]})", "bad_request", "prompts[0].seconds"},
        {R"({"prompts": [{"text": "a person walks", "seconds": -1}]})", "bad_request", "prompts[0].seconds"},
        {R"({"prompts": [{"text": "a person walks"}], "fps": 500})", "bad_request", "fps"},
        {R"({"prompts": [{"text": "a person walks", "seconds": 1}], "fps": 200})", "bad_request", "fps"},
        {R"({"prompts": [{"text": "a person walks"}], "steps": 1000})", "bad_request", "steps"},
        {R"({"prompts": [{"text": "a person walks"}], "steps": 2.5})", "bad_request", "steps"},
        {R"({"prompts": [{"text": "a person walks"}], "seed": -1})", "bad_request", "seed"},
        {R"({"prompts": [{"text": "a person walks"}], "format": "gif"})", "bad_request", "format"},
        {R"({"prompts": [{"text": "a person walks"}], "sampler": "ddpm"})", "bad_request", "sampler"},
        {R"({"prompts": [{"text": "a"}, {"text": "b"}], "loop": true})", "bad_request", "loop"},
        {R"({"prompts": [{"text": "a person walks", "seconds": 50}, {"text": "b", "seconds": 50},
                         {"text": "c", "seconds": 50}]})",
         "bad_request", "at most 120 s"},
        {R"({"prompts": [{"text": ")" + std::string(301, 'w') + R"("}]})", "bad_request", "prompts[0].text"},
        {R"({"prompts": [{"text": "a", "seconds": 1, "seconds": 2}]})", "bad_request",
         "prompts[0].seconds: repeated key"},
        {R"({"steps": 2, "prompts": [{"text": "a"}], "steps": 3})", "bad_request", "steps: repeated key"},
        {R"({"prompts": [{"text": "a", "mix": [[[[[[[[]]]]]]]]}]})", "bad_request", "nested deeper than 8"},
    };
    for (const auto& c : cases) {
        auto r = post("/v1/generate", c.body);
        ASSERT_TRUE(r) << c.body;
        EXPECT_EQ(r->status, 400) << c.body;
        EXPECT_EQ(error_code(r), c.code) << c.body;
        EXPECT_NE(message_of(r).find(c.needle), std::string::npos) << c.body << " -> " << message_of(r);
    }
    json many = {{"prompts", json::array()}};
    for (int i = 0; i < 17; ++i) many["prompts"].push_back({{"text", "a person walks"}, {"seconds", 1}});
    auto r = post("/v1/generate", many.dump());
    EXPECT_EQ(r->status, 400);
    EXPECT_NE(message_of(r).find("1 to 16 prompts"), std::string::npos) << message_of(r);
    // The server is still serving.
    EXPECT_EQ(server_->client()->Get("/healthz")->status, 200);
}

TEST_F(ServeApi, OversizedBodyIs413AndTheServerGoesOn) {
    const std::string big = R"({"prompts": [{"text": ")" + std::string(70000, 'a') + R"("}]})";
    auto r                = post("/v1/generate", big);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 413);
    EXPECT_EQ(error_code(r), "body_too_large");
    EXPECT_EQ(server_->client()->Get("/healthz")->status, 200);
}

TEST_F(ServeApi, RoutingErrors) {
    auto c  = server_->client();
    auto nf = c->Get("/v1/nothing");
    EXPECT_EQ(nf->status, 404);
    EXPECT_EQ(error_code(nf), "not_found");
    auto wrong = c->Get("/v1/generate");
    EXPECT_EQ(wrong->status, 405);
    EXPECT_EQ(error_code(wrong), "method_not_allowed");
    auto na = post("/v1/generate", R"({"prompts": [{"text": "a person walks", "seconds": 1}], "steps": 1})",
                   {{"Accept", "image/png"}});
    EXPECT_EQ(na->status, 406);
    EXPECT_EQ(error_code(na), "not_acceptable");
    auto metrics = c->Get("/metrics");
    ASSERT_EQ(metrics->status, 200);
    const json m = json::parse(metrics->body);
    EXPECT_GT(m["requests"]["total"].get<long>(), 0);
    EXPECT_EQ(m["queue"]["workers"], 2);
    EXPECT_TRUE(m["generate"]["latency_ms"].contains("p99"));
}

TEST_F(ServeApi, StaticFilesStayUnderTheWebFolder) {
    auto c     = server_->client();
    auto index = c->Get("/");
    ASSERT_EQ(index->status, 200);
    EXPECT_NE(index->body.find("viewer"), std::string::npos);
    EXPECT_NE(index->get_header_value("Content-Type").find("text/html"), std::string::npos);
    auto js = c->Get("/js/app.js");
    ASSERT_EQ(js->status, 200);
    EXPECT_EQ(js->body, "console.log(1);");
    EXPECT_NE(js->get_header_value("Content-Type").find("javascript"), std::string::npos);
    for (const char* p : {"/../secret.txt", "/js/../../secret.txt", "/%2e%2e/secret.txt", "/link.txt",
                          "/js/%2E%2E/%2E%2E/secret.txt", "/nothing.html", "/js"}) {
        auto r = c->Get(p);
        ASSERT_TRUE(r) << p;
        EXPECT_NE(r->status, 200) << p;
        EXPECT_EQ(r->body.find("outside the web folder"), std::string::npos) << p;
    }
}

TEST_F(ServeApi, ConcurrentRequestsAllAnswer) {
    const json before = json::parse(server_->client()->Get("/metrics")->body);
    std::vector<std::thread> threads;
    std::atomic<int> ok{0}, busy{0}, other{0};
    for (int i = 0; i < 8; ++i)
        threads.emplace_back([&, i] {
            auto r = post(
                "/v1/generate",
                json{{"prompts", {{{"text", "a person walks"}, {"seconds", 1}}}}, {"seed", i}, {"steps", 1}}
                    .dump());
            if (r && r->status == 200 && json::parse(r->body)["joints"].size() == 20u)
                ++ok;
            else if (r && r->status == 429)
                ++busy;
            else
                ++other;
        });
    for (auto& t : threads) t.join();
    // The queue (16) holds all 8: every one is answered, and counted.
    EXPECT_EQ(ok, 8);
    EXPECT_EQ(busy, 0);
    EXPECT_EQ(other, 0);
    const json after = json::parse(server_->client()->Get("/metrics")->body);
    EXPECT_EQ(after["generate"]["count"].get<long>() - before["generate"]["count"].get<long>(), 8);
}

// A stream: frames in order at the stream's rate, a new prompt starting where the answer says.
TEST_F(ServeApi, StreamDeliversFramesAndTakesANewPrompt) {
    auto c  = server_->client();
    auto op = post("/v1/streams", R"({"text": "a person walks forward", "steps": 2, "segment_seconds": 2})");
    ASSERT_EQ(op->status, 201) << op->body;
    const std::string id = json::parse(op->body)["id"];
    std::vector<json> frames;
    std::vector<json> segments;
    long prompt_start = -1;
    std::string end_reason;
    std::thread reader([&] {
        SseEvents events([&](const std::string& name, const json& data_j) {
            if (name == "frame") frames.push_back(data_j);
            if (name == "segment") segments.push_back(data_j);
            if (name == "end") end_reason = data_j["reason"];
        });
        auto rc = server_->client(30);
        rc->Get(("/v1/streams/" + id).c_str(), [&](const char* data, size_t n) {
            events.feed(data, n);
            return true;
        });
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    auto busy = c->Get(("/v1/streams/" + id).c_str());
    EXPECT_EQ(busy->status, 409);
    auto pr = post("/v1/streams/" + id + "/prompt", R"({"text": "a person jumps", "seed": 4})");
    ASSERT_EQ(pr->status, 202) << pr->body;
    prompt_start = json::parse(pr->body)["start"];
    std::this_thread::sleep_for(std::chrono::milliseconds(3500));
    auto del = c->Delete(("/v1/streams/" + id).c_str());
    ASSERT_EQ(del->status, 200);
    reader.join();
    EXPECT_EQ(end_reason, "deleted");
    ASSERT_GT(frames.size(), 40u);  // 5 s at 20 fps, less the first segment's generation
    for (size_t i = 0; i < frames.size(); ++i) {
        ASSERT_EQ(frames[i]["i"], static_cast<long>(i));
        ASSERT_EQ(frames[i]["joints"].size(), 22u);
    }
    // The new prompt's segment starts at the frame the answer named, after about 2 s of the old.
    bool found = false;
    for (const auto& s : segments)
        if (s["text"] == "a person jumps") {
            found = true;
            EXPECT_EQ(s["start"], prompt_start);
        }
    ASSERT_TRUE(found) << "no segment of the new prompt among " << segments.size();
    ASSERT_GT(prompt_start, 0);
    ASSERT_LT(static_cast<size_t>(prompt_start), frames.size()) << "the reader never reached the new prompt";
    {
        // The join is continuous: the pelvis moves about as far as between neighbouring frames.
        auto pelvis = [&](long i) {
            const auto& p = frames[static_cast<size_t>(i)]["joints"][0];
            return std::array<double, 3>{p[0], p[1], p[2]};
        };
        auto dist = [](auto a, auto b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); };
        EXPECT_LT(dist(pelvis(prompt_start - 1), pelvis(prompt_start)), 0.15);
    }
    EXPECT_EQ(c->Get(("/v1/streams/" + id).c_str())->status, 404);
}

// docs/serve.md's examples (the blocks after "<!-- example: NAME -->"), run against the server.
std::map<std::string, std::string> docs_examples() {
    const std::string md = read_file(fs::path(PF_SOURCE_DIR) / "docs" / "serve.md");
    EXPECT_FALSE(md.empty()) << "docs/serve.md is missing";
    std::map<std::string, std::string> out;
    const std::string marker = "<!-- example: ";
    for (size_t pos = md.find(marker); pos != std::string::npos; pos = md.find(marker, pos + 1)) {
        const size_t name_end  = md.find(" -->", pos);
        const std::string name = md.substr(pos + marker.size(), name_end - pos - marker.size());
        const size_t open      = md.find('\n', md.find("```", name_end)) + 1;
        const size_t close     = md.find("\n```", open);
        out[name]              = md.substr(open, close - open);
    }
    return out;
}

// The same keys at every level (maps keyed by data, such as by_status, are not compared).
void expect_same_shape(const json& documented, const json& actual, const std::string& where) {
    if (!documented.is_object()) return;
    ASSERT_TRUE(actual.is_object()) << where;
    std::set<std::string> d, a;
    for (const auto& [k, _] : documented.items()) d.insert(k);
    for (const auto& [k, _] : actual.items()) a.insert(k);
    EXPECT_EQ(d, a) << where;
    for (const auto& [k, v] : documented.items())
        if (actual.contains(k) && k != "by_status" && k != "by_route")
            expect_same_shape(v, actual[k], where + "." + k);
}

// The top-level "key": names of one documented data line, which is not JSON (placeholders).
std::set<std::string> keys_in(const std::string& line) {
    std::set<std::string> keys;
    int depth = 0;
    for (size_t i = 0; i < line.size(); ++i) {
        const char ch = line[i];
        if (ch == '{' || ch == '[') ++depth;
        if (ch == '}' || ch == ']') --depth;
        if (ch == '"' && depth == 1) {
            const size_t end = line.find('"', i + 1);
            if (end != std::string::npos && end + 1 < line.size() && line[end + 1] == ':')
                keys.insert(line.substr(i + 1, end - i - 1));
            i = end;
        }
    }
    return keys;
}

TEST_F(ServeApi, DocsExamplesAreWhatTheServerDoes) {
    const auto ex = docs_examples();
    for (const char* name : {"error-request", "error-answer", "model-answer", "metrics-answer",
                             "generate-request", "stream-request", "stream-answer", "stream-events",
                             "prompt-request", "prompt-answer", "delete-answer"})
        ASSERT_TRUE(ex.count(name)) << "docs/serve.md has no example " << name;
    auto c = server_->client();
    {
        SCOPED_TRACE("the error example is the answer, word for word");
        auto r = post("/v1/generate", ex.at("error-request"));
        ASSERT_TRUE(r);
        EXPECT_EQ(json::parse(r->body), json::parse(ex.at("error-answer")));
        EXPECT_EQ(r->status, json::parse(ex.at("error-answer"))["error"]["status"]);
    }
    {
        SCOPED_TRACE("/v1/model: the documented limits and defaults are the ones served");
        const json doc = json::parse(ex.at("model-answer"));
        const json got = json::parse(c->Get("/v1/model")->body);
        expect_same_shape(doc, got, "model");
        EXPECT_EQ(doc["limits"], got["limits"]);
        EXPECT_EQ(doc["defaults"], got["defaults"]);
        EXPECT_EQ(doc["fps"], got["fps"]);
        EXPECT_EQ(doc["feature_dim"], got["feature_dim"]);
        EXPECT_EQ(doc["skeleton"]["name"], got["skeleton"]["name"]);
    }
    expect_same_shape(json::parse(ex.at("metrics-answer")), json::parse(c->Get("/metrics")->body), "metrics");
    {
        SCOPED_TRACE("the generate example is served");
        auto r = post("/v1/generate", ex.at("generate-request"));
        ASSERT_TRUE(r);
        ASSERT_EQ(r->status, 200) << r->body.substr(0, 300);
        EXPECT_EQ(json::parse(r->body)["n_frames"], 140);  // 5 s at 20 fps + 40 frames
    }
    auto op = post("/v1/streams", ex.at("stream-request"));
    ASSERT_TRUE(op);
    ASSERT_EQ(op->status, 201) << op->body;
    const json opened = json::parse(op->body);
    expect_same_shape(json::parse(ex.at("stream-answer")), opened, "stream");
    const std::string id = opened["id"];
    // The events: each documented event's data has the keys the server's has.
    std::map<std::string, std::set<std::string>> documented, served;
    std::mutex served_mutex;
    auto has_served = [&](const std::string& event) {
        std::lock_guard lock(served_mutex);
        return served.count(event) > 0;
    };
    {
        std::istringstream lines(ex.at("stream-events"));
        std::string line, event;
        while (std::getline(lines, line)) {
            if (line.rfind("event: ", 0) == 0) event = line.substr(7);
            if (line.rfind("data: ", 0) == 0) documented[event] = keys_in(line);
        }
    }
    auto rc = server_->client(30);
    std::thread reader([&] {
        SseEvents events([&](const std::string& name, const json& data) {
            std::set<std::string> keys;
            for (const auto& [k, _] : data.items()) keys.insert(k);
            std::lock_guard lock(served_mutex);
            served[name] = keys;
        });
        rc->Get(("/v1/streams/" + id).c_str(), [&](const char* data, size_t n) {
            events.feed(data, n);
            return true;
        });
    });
    for (int i = 0; i < 500 && !has_served("frame"); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    auto pr = post("/v1/streams/" + id + "/prompt", ex.at("prompt-request"));
    ASSERT_TRUE(pr);
    ASSERT_EQ(pr->status, 202) << pr->body;
    expect_same_shape(json::parse(ex.at("prompt-answer")), json::parse(pr->body), "prompt");
    auto del = c->Delete(("/v1/streams/" + id).c_str());
    ASSERT_EQ(del->status, 200);
    expect_same_shape(json::parse(ex.at("delete-answer")), json::parse(del->body), "delete");
    reader.join();
    for (const auto& [event, keys] : documented) {
        ASSERT_TRUE(served.count(event)) << "no " << event << " event was sent";
        EXPECT_EQ(keys, served[event]) << "the " << event << " event's keys";
    }
}

// One small server for the limits (a server start is most of a test's time): the queue, the
// streams, then SIGTERM.
TEST(ServeLimits, QueueStreamsAndSigterm) {
    ServerProcess s(bundled_model(),
                    {"--workers", "1", "--queue", "1", "--max-streams", "1", "--stream-idle-timeout", "1"});
    ASSERT_TRUE(s.started());
    {
        SCOPED_TRACE("a full queue is 429 with Retry-After");
        std::vector<std::thread> threads;
        std::atomic<int> ok{0}, full{0}, other{0};
        std::atomic<bool> retry_after{true};
        for (int i = 0; i < 6; ++i)
            threads.emplace_back([&] {
                auto r = s.client()->Post(
                    "/v1/generate",
                    R"({"prompts": [{"text": "a person walks", "seconds": 9.8}], "steps": 10})", kJson);
                if (r && r->status == 200) {
                    ++ok;
                } else if (r && r->status == 429) {
                    ++full;
                    if (r->get_header_value("Retry-After") != "1" || error_code(r) != "queue_full")
                        retry_after = false;
                } else {
                    ++other;
                }
            });
        for (auto& t : threads) t.join();
        EXPECT_EQ(other, 0);
        EXPECT_GE(full, 1);
        EXPECT_GE(ok, 1);
        EXPECT_TRUE(retry_after);
        const json m = json::parse(s.client()->Get("/metrics")->body);
        EXPECT_EQ(m["queue"]["rejected"], full.load());
    }
    {
        SCOPED_TRACE("streams are bounded and idle ones close");
        auto c   = s.client();
        auto one = c->Post("/v1/streams", R"({"text": "a person walks", "steps": 1})", kJson);
        ASSERT_EQ(one->status, 201);
        auto two = c->Post("/v1/streams", R"({"text": "a person walks", "steps": 1})", kJson);
        EXPECT_EQ(two->status, 429);
        EXPECT_EQ(error_code(two), "too_many_streams");
        auto bad = c->Post("/v1/streams", R"({"text": "a person walks", "fps": "fast"})", kJson);
        EXPECT_EQ(bad->status, 400);
        EXPECT_NE(message_of(bad).find("fps"), std::string::npos);
        std::this_thread::sleep_for(std::chrono::milliseconds(2500));
        const std::string id = json::parse(one->body)["id"];
        EXPECT_EQ(c->Get(("/v1/streams/" + id).c_str())->status, 404);
        EXPECT_EQ(c->Post("/v1/streams", R"({"text": "a person walks", "steps": 1})", kJson)->status, 201);
    }
    {
        SCOPED_TRACE("SIGTERM stops the server; a job in flight is finished, not cut off");
        int status  = 0;
        long frames = 0;
        std::thread t([&] {
            auto r = s.client()->Post(
                "/v1/generate", R"({"prompts": [{"text": "a person walks", "seconds": 60}], "steps": 100})",
                kJson);
            if (!r) return;
            status = r->status;
            if (status == 200) frames = json::parse(r->body)["joints"].size();
        });
        // SIGTERM only once the job runs (a worker is busy).
        bool running = false;
        for (int i = 0; i < 500 && !running; ++i) {
            auto m  = s.client()->Get("/metrics");
            running = m && json::parse(m->body)["queue"]["busy"].get<int>() >= 1;
            if (!running) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        ASSERT_TRUE(running) << "the job never started";
        RunResult r = s.terminate(60);
        t.join();
        EXPECT_EQ(status, 200) << "the job in flight was cut off";
        EXPECT_EQ(frames, 1200);
        EXPECT_FALSE(r.timed_out);
        EXPECT_EQ(r.signal, 0) << r.describe();
        EXPECT_EQ(r.exit_code, 0) << r.describe();
    }
}

TEST(ServeLimits, BadFlagsAreInputErrors) {
    RunResult r = run({"serve", "--model", "/nonexistent/model.pfb", "--port", "0"}, 30);
    EXPECT_TRUE(is_input_error(r, {"/nonexistent/model.pfb", "--model"}));
}

}  // namespace
}  // namespace phasefusion::test
