// The ABI's growth rule (include/phasefusion.h): a program built against an older, smaller
// pf_options or pf_prompt keeps working; the library reads only the bytes its struct_size covers.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "phasefusion.h"

namespace {

// What an older header would have declared: the same fields up to `threads` (pf_options) and
// `blend_frames` (pf_prompt), the later ones not yet there.
struct OptionsV0 {
    size_t struct_size;
    double fps, tempo;
    uint64_t seed;
    double guidance;
    int32_t steps, blend_frames, loop, in_place, cleanup, threads;
};
struct PromptV0 {
    size_t struct_size;
    const char* text;
    double seconds;
    int32_t frames, has_seed;
    uint64_t seed;
    double guidance;
    int32_t blend_frames;
};
static_assert(sizeof(OptionsV0) < sizeof(pf_options));
static_assert(offsetof(OptionsV0, threads) == offsetof(pf_options, threads));
static_assert(sizeof(PromptV0) < sizeof(pf_prompt));
static_assert(offsetof(PromptV0, blend_frames) == offsetof(pf_prompt, blend_frames));

const pf_model* model() {
    static pf_model* m = [] {
        pf_model* p = nullptr;
        EXPECT_EQ(pf_model_load(nullptr, &p), PF_OK) << pf_last_error();
        return p;
    }();
    return m;
}

std::string joints_of(pf_result* r) {
    return std::string(reinterpret_cast<const char*>(pf_result_joints(r)),
                       sizeof(float) * 66 * static_cast<size_t>(pf_result_frames(r)));
}

TEST(CApiAbi, AnOlderSmallerOptionsAndPromptStructAreAccepted) {
    // Heap blocks of exactly the old sizes: a library that read sizeof(pf_options) would read past
    // them (and AddressSanitizer, in the asan suite, would say so).
    auto old_options = std::make_unique<OptionsV0>();
    auto old_prompt  = std::make_unique<PromptV0>();
    ASSERT_EQ(pf_options_init(reinterpret_cast<pf_options*>(old_options.get()), sizeof(OptionsV0)), PF_OK);
    ASSERT_EQ(pf_prompt_init(reinterpret_cast<pf_prompt*>(old_prompt.get()), sizeof(PromptV0)), PF_OK);
    EXPECT_EQ(old_options->struct_size, sizeof(OptionsV0));
    EXPECT_EQ(old_prompt->struct_size, sizeof(PromptV0));
    old_options->seed    = 5;
    old_options->threads = 1;
    old_prompt->text     = "a person walks forward";
    old_prompt->frames   = 60;

    pf_result* old_r = nullptr;
    ASSERT_EQ(pf_generate(model(), reinterpret_cast<const pf_prompt*>(old_prompt.get()), 1,
                          reinterpret_cast<const pf_options*>(old_options.get()), &old_r),
              PF_OK)
        << pf_last_error();

    pf_options now   = pf_default_options();
    now.seed         = 5;
    now.threads      = 1;
    pf_prompt p      = pf_default_prompt();
    p.text           = "a person walks forward";
    p.frames         = 60;
    pf_result* new_r = nullptr;
    ASSERT_EQ(pf_generate(model(), &p, 1, &now, &new_r), PF_OK) << pf_last_error();
    EXPECT_EQ(pf_result_frames(old_r), 60);
    EXPECT_EQ(joints_of(old_r), joints_of(new_r));  // the missing fields took their defaults
    pf_result_free(old_r);
    pf_result_free(new_r);
}

TEST(CApiAbi, InitWritesOnlyTheBytesItIsGiven) {
    std::vector<unsigned char> block(sizeof(pf_options) + 16, 0xAB);
    ASSERT_EQ(pf_options_init(reinterpret_cast<pf_options*>(block.data()), sizeof(OptionsV0)), PF_OK);
    for (size_t i = sizeof(OptionsV0); i < block.size(); ++i) ASSERT_EQ(block[i], 0xAB) << "byte " << i;
    OptionsV0 v0;
    std::memcpy(&v0, block.data(), sizeof v0);
    const pf_options full = pf_default_options();
    EXPECT_EQ(v0.fps, full.fps);
    EXPECT_EQ(v0.steps, full.steps);
    EXPECT_EQ(v0.cleanup, 1);
}

TEST(CApiAbi, AStructLargerThanTheLibraryKnowsIsRefusedNamingIt) {
    pf_options o  = pf_default_options();
    o.struct_size = sizeof(pf_options) + 8;  // a newer header's: its extra fields would be ignored
    pf_prompt p   = pf_default_prompt();
    p.text        = "a person walks forward";
    pf_result* r  = nullptr;
    EXPECT_EQ(pf_generate(model(), &p, 1, &o, &r), PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("options.struct_size"), std::string::npos) << pf_last_error();
    o             = pf_default_options();
    p.struct_size = 0;
    EXPECT_EQ(pf_generate(model(), &p, 1, &o, &r), PF_ERROR_BAD_INPUT);
    EXPECT_NE(std::string(pf_last_error()).find("prompts[0].struct_size"), std::string::npos)
        << pf_last_error();
}

}  // namespace
