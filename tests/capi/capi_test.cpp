// libphasefusion through its C API, against the CLI's files for the same requests (issue 32): the
// library must be the same pipeline, not a second one that drifts.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli/cli_run.h"
#include "core/atomic_file.h"
#include "phasefusion.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const char* kWalk = "a person walks forward";

struct ModelDeleter {
    void operator()(pf_model* m) const { pf_model_free(m); }
};
struct ResultDeleter {
    void operator()(pf_result* r) const { pf_result_free(r); }
};
using ModelPtr  = std::unique_ptr<pf_model, ModelDeleter>;
using ResultPtr = std::unique_ptr<pf_result, ResultDeleter>;

// The bundled model, loaded once for the whole suite (pf_model_load(NULL) finds it from the
// library's own place: build/ beside the source tree's models/).
const pf_model* bundled() {
    static pf_model* model = [] {
        pf_model* m = nullptr;
        EXPECT_EQ(pf_model_load(nullptr, &m), PF_OK) << pf_last_error();
        return m;
    }();
    return model;
}

ResultPtr generate(const std::vector<pf_prompt>& prompts, const pf_options& options) {
    pf_result* r = nullptr;
    EXPECT_EQ(pf_generate(bundled(), prompts.data(), prompts.size(), &options, &r), PF_OK) << pf_last_error();
    return ResultPtr(r);
}

pf_prompt prompt(const char* text, double seconds) {
    pf_prompt p = pf_default_prompt();
    p.text      = text;
    p.seconds   = seconds;
    return p;
}

pf_options options_seed(uint64_t seed) {
    pf_options o = pf_default_options();
    o.seed       = seed;
    o.threads    = 1;  // the CLI runs below use --threads 1: the same bytes, whatever the cores
    return o;
}

std::string file_of(pf_result* r, pf_format f) {
    const char* data = nullptr;
    size_t size      = 0;
    EXPECT_EQ(pf_result_file(r, f, &data, &size), PF_OK) << pf_last_error();
    return data ? std::string(data, size) : std::string();
}

// The CLI's output for the walk, 10 s, seed 1, in `ext`.
std::string cli_walk(const TempDir& dir, const std::string& ext, const std::vector<std::string>& extra = {}) {
    const fs::path out         = dir / ("cli." + ext);
    std::vector<std::string> a = {"generate",  kWalk, "--seconds",     "10", "--seed",    "1",
                                  "--threads", "1",   "--no-progress", "-o", out.string()};
    a.insert(a.end(), extra.begin(), extra.end());
    const RunResult r = run(a, 120);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    return read_file(out);
}

double max_joint_difference(const json& motion, const float* joints, int frames) {
    double worst = 0;
    EXPECT_EQ(motion["joints"].size(), static_cast<size_t>(frames));
    for (int t = 0; t < frames; ++t)
        for (int j = 0; j < 22; ++j)
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(motion["joints"][t][j][c].get<double>() -
                                                 joints[(static_cast<size_t>(t) * 22 + j) * 3 + c]));
    return worst;
}

TEST(CApi, TheReadmeWalksJointsAreTheCliJsonsWithinAMicrometre) {
    TempDir dir;
    const json cli = json::parse(cli_walk(dir, "json"));
    auto r         = generate({prompt(kWalk, 10)}, options_seed(1));
    ASSERT_TRUE(r);
    ASSERT_EQ(pf_result_frames(r.get()), 200);
    ASSERT_EQ(pf_result_joint_count(r.get()), 22);
    EXPECT_DOUBLE_EQ(pf_result_fps(r.get()), 20);
    // The JSON holds 6 decimals: half a micrometre of rounding, plus float32's.
    EXPECT_LE(max_joint_difference(cli, pf_result_joints(r.get()), 200), 1e-6);
}

TEST(CApi, ItsFilesAreTheCliFilesByteForByte) {
    TempDir dir;
    auto r = generate({prompt(kWalk, 10)}, options_seed(1));
    ASSERT_TRUE(r);
    EXPECT_EQ(file_of(r.get(), PF_FORMAT_JSON), cli_walk(dir, "json"));
    EXPECT_EQ(file_of(r.get(), PF_FORMAT_BVH), cli_walk(dir, "bvh"));
    EXPECT_EQ(file_of(r.get(), PF_FORMAT_NPY), cli_walk(dir, "npy"));
    EXPECT_EQ(file_of(r.get(), PF_FORMAT_GLB), cli_walk(dir, "glb"));
    // Asked twice: the same borrowed bytes.
    const char *a = nullptr, *b = nullptr;
    size_t na = 0, nb = 0;
    ASSERT_EQ(pf_result_file(r.get(), PF_FORMAT_BVH, &a, &na), PF_OK);
    ASSERT_EQ(pf_result_file(r.get(), PF_FORMAT_BVH, &b, &nb), PF_OK);
    EXPECT_EQ(a, b);
    EXPECT_EQ(na, nb);
}

TEST(CApi, TheSideFileIsTheOneTheCliWritesBesideABvh) {
    TempDir dir;
    cli_walk(dir, "bvh");  // writes cli.bvh and cli.bvh.json
    auto r           = generate({prompt(kWalk, 10)}, options_seed(1));
    const char* data = nullptr;
    size_t size      = 0;
    ASSERT_EQ(pf_result_side_file(r.get(), "cli.bvh", &data, &size), PF_OK) << pf_last_error();
    EXPECT_EQ(std::string(data, size), read_file(dir / "cli.bvh.json"));
    EXPECT_EQ(pf_result_side_file(r.get(), nullptr, &data, &size), PF_ERROR_BAD_INPUT);
}

TEST(CApi, UnknownWordsAreTheNoticesTheCliPrints) {
    TempDir dir;
    const fs::path out = dir / "z.json";
    const RunResult c  = run(
         {"generate", "a person zorbles forward", "--frames", "20", "--no-progress", "-o", out.string()}, 120);
    ASSERT_EQ(c.exit_code, 0) << c.describe();
    auto r = generate({prompt("a person zorbles forward", 1)}, options_seed(1));
    ASSERT_EQ(pf_result_notice_count(r.get()), 1);
    const std::string notice = pf_result_notice(r.get(), 0);
    EXPECT_NE(notice.find("does not know: zorbles"), std::string::npos) << notice;
    // The CLI's warning is the same sentence up to the model's path, which it names as given.
    const std::string head = notice.substr(0, notice.find("'phasefusion info"));
    EXPECT_NE(c.err.find(head), std::string::npos) << c.err;
    EXPECT_EQ(pf_result_notice(r.get(), 1), nullptr);
    auto known = generate({prompt(kWalk, 1)}, options_seed(1));
    EXPECT_EQ(pf_result_notice_count(known.get()), 0);
}

TEST(CApi, WithoutTheCleanupItIsTheCliNoCleanupFile) {
    TempDir dir;
    pf_options o = options_seed(1);
    o.cleanup    = 0;
    auto r       = generate({prompt(kWalk, 10)}, o);
    ASSERT_TRUE(r);
    EXPECT_EQ(pf_result_contacts(r.get()), nullptr);
    EXPECT_EQ(file_of(r.get(), PF_FORMAT_JSON), cli_walk(dir, "json", {"--no-cleanup"}));
}

TEST(CApi, TheC99ExampleWritesTheCliWalk) {
    TempDir dir;
    const fs::path out = dir / "example.json";
    // The example leaves threads at their default (all cores): so does this CLI run.
    const fs::path cli_out = dir / "cli_all_cores.json";
    const RunResult made   = run(
          {"generate", kWalk, "--seconds", "10", "--seed", "1", "--no-progress", "-o", cli_out.string()}, 120);
    ASSERT_EQ(made.exit_code, 0) << made.describe();
    const json cli    = json::parse(read_file(cli_out));
    const RunResult r = run_program(PF_EXAMPLE_EXE, {out.string()}, 120);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_NE(r.out.find("200 frames at 20 fps"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("step 10/10"), std::string::npos) << r.err;  // its progress callback ran
    const json mine = json::parse(read_file(out));
    ASSERT_EQ(mine["joints"].size(), 200u);
    double worst = 0;
    for (size_t t = 0; t < 200; ++t)
        for (size_t j = 0; j < 22; ++j)
            for (size_t c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(mine["joints"][t][j][c].get<double>() -
                                                 cli["joints"][t][j][c].get<double>()));
    EXPECT_LE(worst, 1e-6);
    EXPECT_EQ(read_file(out), read_file(cli_out));  // and in fact the same bytes
}

TEST(CApi, ContactsAreTheJsonsContacts) {
    auto r = generate({prompt(kWalk, 10)}, options_seed(1));
    ASSERT_TRUE(r);
    const uint8_t* c = pf_result_contacts(r.get());
    ASSERT_NE(c, nullptr);
    const json m = json::parse(file_of(r.get(), PF_FORMAT_JSON));
    ASSERT_EQ(m["contacts"].size(), 200u);
    int touching = 0;
    for (int t = 0; t < 200; ++t)
        for (int k = 0; k < 4; ++k) {
            ASSERT_EQ(m["contacts"][t][k].get<int>(), c[t * 4 + k]) << "frame " << t << " channel " << k;
            touching += c[t * 4 + k];
        }
    EXPECT_GT(touching, 100);  // a walk stands on a foot most of the time
}

// The rotations, rest offsets and parents the result hands out are a skeleton whose forward
// kinematics is the joints: an engine that poses its bones with them sees the same motion.
TEST(CApi, LocalRotationsAndRestOffsetsPoseTheJoints) {
    auto r = generate({prompt(kWalk, 10)}, options_seed(1));
    ASSERT_TRUE(r);
    const float* q      = pf_result_local_rotations(r.get());
    const float* rest   = pf_result_rest_offsets(r.get());
    const int32_t* par  = pf_result_parents(r.get());
    const float* joints = pf_result_joints(r.get());
    const float* root   = pf_result_root(r.get());
    ASSERT_TRUE(q && rest && par && joints && root);
    EXPECT_STREQ(pf_result_joint_name(r.get(), 0), "pelvis");
    EXPECT_EQ(pf_result_joint_name(r.get(), 22), nullptr);
    struct Q {
        double w, x, y, z;
    };
    auto mul = [](const Q& a, const Q& b) {
        return Q{a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                 a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                 a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
    };
    double worst = 0, worst_norm = 0;
    for (int t = 0; t < 200; ++t) {
        std::vector<Q> global(22);
        std::vector<std::array<double, 3>> pos(22);
        for (int j = 0; j < 22; ++j) {
            const float* l = q + (static_cast<size_t>(t) * 22 + j) * 4;
            const Q local{l[0], l[1], l[2], l[3]};
            worst_norm = std::max(worst_norm, std::abs(std::sqrt(local.w * local.w + local.x * local.x +
                                                                 local.y * local.y + local.z * local.z) -
                                                       1));
            if (par[j] < 0) {
                ASSERT_EQ(j, 0);
                global[j] = local;
                pos[j]    = {root[t * 3], root[t * 3 + 1], root[t * 3 + 2]};
            } else {
                ASSERT_LT(par[j], j);
                const Q& g = global[static_cast<size_t>(par[j])];
                global[j]  = mul(g, local);
                const Q v{0, rest[j * 3], rest[j * 3 + 1], rest[j * 3 + 2]};
                const Q w     = mul(mul(g, v), Q{g.w, -g.x, -g.y, -g.z});
                const auto& p = pos[static_cast<size_t>(par[j])];
                pos[j]        = {p[0] + w.x, p[1] + w.y, p[2] + w.z};
            }
            for (int c = 0; c < 3; ++c)
                worst =
                    std::max(worst, std::abs(pos[j][c] - joints[(static_cast<size_t>(t) * 22 + j) * 3 + c]));
        }
    }
    EXPECT_LE(worst_norm, 1e-5);
    EXPECT_LE(worst, 1e-5);  // metres: float32 rotations over a 7-bone chain
    for (int c = 0; c < 3; ++c) EXPECT_EQ(rest[c], 0.0f);
}

TEST(CApi, SegmentsAreThePromptsAsPlayed) {
    auto r = generate({prompt(kWalk, 4), prompt("a person jumps", 2)}, options_seed(1));
    ASSERT_TRUE(r);
    ASSERT_EQ(pf_result_segment_count(r.get()), 2);
    int32_t s0 = -1, e0 = -1, s1 = -1, e1 = -1;
    const char *t0 = nullptr, *t1 = nullptr;
    ASSERT_EQ(pf_result_segment(r.get(), 0, &s0, &e0, &t0), PF_OK);
    ASSERT_EQ(pf_result_segment(r.get(), 1, &s1, &e1, &t1), PF_OK);
    EXPECT_EQ(s0, 0);
    EXPECT_EQ(e0, 80);
    EXPECT_EQ(s1, 80);
    EXPECT_EQ(e1, 120);
    EXPECT_STREQ(t0, kWalk);
    EXPECT_STREQ(t1, "a person jumps");
    EXPECT_EQ(pf_result_frames(r.get()), 120);
    EXPECT_EQ(pf_result_segment(r.get(), 2, nullptr, nullptr, nullptr), PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("index"), std::string::npos) << pf_last_error();
}

// The body of POST /v1/generate answers what the server answers: the CLI's bytes for the same take
// (the server is tested against the CLI in tests/serve).
TEST(CApi, AJsonRequestIsAnsweredAsTheServerAnswersIt) {
    TempDir dir;
    pf_result* raw = nullptr;
    ASSERT_EQ(pf_generate_json(
                  bundled(), R"({"prompts": [{"text": "a person walks forward", "seconds": 10}], "seed": 1})",
                  nullptr, nullptr, &raw),
              PF_OK)
        << pf_last_error();
    ResultPtr r(raw);
    const char* data = nullptr;
    size_t size      = 0;
    ASSERT_EQ(pf_result_file_default(r.get(), &data, &size), PF_OK);
    // The server's bodies have no threads field: compare with the CLI on all cores.
    const fs::path out = dir / "cli.json";
    const RunResult c =
        run({"generate", kWalk, "--seconds", "10", "--seed", "1", "--no-progress", "-o", out.string()}, 120);
    ASSERT_EQ(c.exit_code, 0) << c.describe();
    EXPECT_EQ(std::string(data, size), read_file(out));

    ASSERT_EQ(pf_generate_json(bundled(),
                               R"({"prompts": [{"text": "a person jumps", "seconds": 2}], "format": "bvh"})",
                               nullptr, nullptr, &raw),
              PF_OK)
        << pf_last_error();
    ResultPtr bvh(raw);
    ASSERT_EQ(pf_result_file_default(bvh.get(), &data, &size), PF_OK);
    EXPECT_EQ(std::string(data, 9), "HIERARCHY");
}

TEST(CApi, AJsonRequestMeetsTheServersLimits) {
    pf_result* r = nullptr;
    // 61 s is over the server's 60 s a prompt, though the CLI takes an hour.
    EXPECT_EQ(pf_generate_json(bundled(), R"({"prompts": [{"text": "a person jumps", "seconds": 61}]})",
                               nullptr, nullptr, &r),
              PF_ERROR_BAD_INPUT);
    EXPECT_EQ(r, nullptr);
    EXPECT_NE(std::string(pf_last_error()).find("prompts[0].seconds"), std::string::npos) << pf_last_error();
    EXPECT_EQ(pf_generate_json(bundled(), R"({"prompts": [{"text": "a person jumps"}], "colour": 1})",
                               nullptr, nullptr, &r),
              PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("colour"), std::string::npos) << pf_last_error();
    EXPECT_EQ(pf_generate_json(bundled(), "{not json", nullptr, nullptr, &r), PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("JSON"), std::string::npos) << pf_last_error();
}

TEST(CApi, BadInputIsACodeAndAMessageNamingTheField) {
    pf_result* r = nullptr;
    pf_prompt p  = prompt(kWalk, -1);
    pf_options o = pf_default_options();
    EXPECT_EQ(pf_generate(bundled(), &p, 1, &o, &r), PF_ERROR_BAD_INPUT);
    EXPECT_EQ(r, nullptr);
    EXPECT_NE(std::string(pf_last_error()).find("prompts[0].seconds"), std::string::npos) << pf_last_error();

    p     = prompt(kWalk, 2);
    o.fps = 0;
    EXPECT_EQ(pf_generate(bundled(), &p, 1, &o, &r), PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("options.fps"), std::string::npos) << pf_last_error();

    o      = pf_default_options();
    p.text = nullptr;
    EXPECT_EQ(pf_generate(bundled(), &p, 1, &o, &r), PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("prompts[0].text"), std::string::npos) << pf_last_error();

    p = prompt(kWalk, 2);
    EXPECT_EQ(pf_generate(bundled(), &p, 0, &o, &r), PF_ERROR_BAD_INPUT);
    EXPECT_EQ(pf_generate(nullptr, &p, 1, &o, &r), PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("model"), std::string::npos) << pf_last_error();
    o.steps = 0;
    EXPECT_EQ(pf_generate(bundled(), &p, 1, &o, &r), PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("options.steps"), std::string::npos) << pf_last_error();

    // A good call clears the message.
    o = pf_default_options();
    ASSERT_EQ(pf_generate(bundled(), &p, 1, &o, &r), PF_OK);
    EXPECT_STREQ(pf_last_error(), "");
    pf_result_free(r);
}

TEST(CApi, AMissingModelIsAnErrorNamingTheFile) {
    pf_model* m = reinterpret_cast<pf_model*>(0x1);
    EXPECT_EQ(pf_model_load("/nonexistent/model.pfb", &m), PF_ERROR_BAD_INPUT);
    EXPECT_EQ(m, nullptr);
    EXPECT_NE(std::string(pf_last_error()).find("/nonexistent/model.pfb"), std::string::npos)
        << pf_last_error();
    TempDir dir;
    write_file_atomic(dir / "junk.pfb", "not a model");
    EXPECT_NE(pf_model_load((dir / "junk.pfb").c_str(), &m), PF_OK);
    EXPECT_EQ(m, nullptr);
    EXPECT_NE(std::string(pf_last_error()).find("junk.pfb"), std::string::npos) << pf_last_error();
}

struct ProgressLog {
    std::vector<std::pair<int, int>> calls;
    int cancel_at = -1;
};

int record_progress(void* user, int done, int total) {
    auto* log = static_cast<ProgressLog*>(user);
    log->calls.emplace_back(done, total);
    return done == log->cancel_at ? 1 : 0;
}

TEST(CApi, TheProgressCallbackCountsStepsAndCanCancel) {
    pf_prompt p  = prompt(kWalk, 2);
    pf_options o = pf_default_options();
    ProgressLog all;
    o.progress           = record_progress;
    o.progress_user_data = &all;
    pf_result* r         = nullptr;
    ASSERT_EQ(pf_generate(bundled(), &p, 1, &o, &r), PF_OK) << pf_last_error();
    pf_result_free(r);
    ASSERT_EQ(all.calls.size(), static_cast<size_t>(o.steps));
    EXPECT_EQ(all.calls.back(), std::make_pair(o.steps, o.steps));

    ProgressLog stop;
    stop.cancel_at       = 3;
    o.progress_user_data = &stop;
    r                    = reinterpret_cast<pf_result*>(0x1);
    EXPECT_EQ(pf_generate(bundled(), &p, 1, &o, &r), PF_ERROR_CANCELLED);
    EXPECT_EQ(r, nullptr);
    EXPECT_EQ(stop.calls.size(), 3u);  // nothing ran after the step that said stop
    EXPECT_NE(std::string(pf_last_error()).find("cancel"), std::string::npos) << pf_last_error();
}

// One model, many threads generating (the header's promise): each thread's motion is what the
// same request gives alone.
TEST(CApi, ManyThreadsGeneratingOnOneModelGetWhatEachGetsAlone) {
    for (const int compute_threads : {1, 0}) {  // one each, and all cores each
        SCOPED_TRACE(compute_threads);
        constexpr int kThreads = 4;
        std::vector<std::string> alone(kThreads), together(kThreads);
        auto one = [compute_threads](int k) {
            pf_prompt p  = prompt(k % 2 ? "a person jumps" : kWalk, 3);
            pf_options o = options_seed(static_cast<uint64_t>(10 + k));
            o.threads    = compute_threads;
            pf_result* r = nullptr;
            if (pf_generate(bundled(), &p, 1, &o, &r) != PF_OK)
                return std::string("error: ") + pf_last_error();
            std::string bytes(reinterpret_cast<const char*>(pf_result_joints(r)),
                              sizeof(float) * 22 * 3 * static_cast<size_t>(pf_result_frames(r)));
            pf_result_free(r);
            return bytes;
        };
        for (int k = 0; k < kThreads; ++k) alone[k] = one(k);
        std::vector<std::thread> threads;
        for (int k = 0; k < kThreads; ++k) threads.emplace_back([&, k] { together[k] = one(k); });
        for (auto& t : threads) t.join();
        for (int k = 0; k < kThreads; ++k) {
            ASSERT_GT(alone[k].size(), 100u) << alone[k];
            ASSERT_EQ(together[k].size(), alone[k].size()) << "thread " << k;
            const auto* a = reinterpret_cast<const float*>(alone[k].data());
            const auto* b = reinterpret_cast<const float*>(together[k].data());
            float worst   = 0;
            for (size_t i = 0; i < alone[k].size() / sizeof(float); ++i)
                worst = std::max(worst, std::abs(a[i] - b[i]));
            EXPECT_EQ(worst, 0.0f) << "thread " << k;  // same seed, same build: same bytes
        }
        EXPECT_NE(alone[0], alone[2]);  // the seeds differ
    }
}

TEST(CApi, AnUnknownFormatIsRefused) {
    auto r               = generate({prompt(kWalk, 1)}, options_seed(1));
    const char* data     = nullptr;
    size_t size          = 0;
    volatile int unknown = 7;  // what a newer header's format would be to this library
    EXPECT_EQ(pf_result_file(r.get(), static_cast<pf_format>(unknown), &data, &size), PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("not a format"), std::string::npos) << pf_last_error();
}

TEST(CApi, TheVersionIsTheClis) {
    EXPECT_EQ(pf_abi_version(), static_cast<uint32_t>(PF_ABI_VERSION));
    const RunResult v = run({"--version"});
    ASSERT_EQ(v.exit_code, 0) << v.describe();
    EXPECT_EQ(v.out, std::string("phasefusion ") + pf_version() + "\n");
    EXPECT_EQ(pf_model_feature_dim(bundled()), 263);
    EXPECT_EQ(std::strlen(pf_model_digest(bundled())), 64u);
}

}  // namespace
}  // namespace phasefusion::test
