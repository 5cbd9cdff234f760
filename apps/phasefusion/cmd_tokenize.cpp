#include <cstdio>
#include <string>

#include "command.h"
#include "text/clip_tokenizer.h"

namespace phasefusion::cli {

RunFn setup_tokenize(CLI::App& app) {
    struct Options {
        std::string vocab = "../shared/data/clip/bpe_simple_vocab_16e6.txt.gz";
        std::string text;
        int context_length = 77;
    };
    auto o = std::make_shared<Options>();
    app.add_option("--vocab", o->vocab, "CLIP's BPE merges, bpe_simple_vocab_16e6.txt.gz from openai/CLIP")
        ->envname("PHASEFUSION_CLIP_VOCAB")
        ->capture_default_str();
    app.add_option("--text", o->text, "The caption to tokenize (UTF-8)")->required();
    app.add_option("--context-length", o->context_length,
                   "At most this many ids; longer captions are cut and end with <|endoftext|>")
        ->check(CLI::Range(1, 1 << 20))
        ->capture_default_str();
    return [o]() {
        const auto tokenizer       = text::ClipTokenizer::from_file(o->vocab);
        const std::vector<int> ids = tokenizer.tokenize(o->text, o->context_length);
        // clip.tokenize's ids from <|startoftext|> to <|endoftext|>, without the zero padding.
        std::string line;
        for (int id : ids) line += (line.empty() ? "" : " ") + std::to_string(id);
        line += '\n';
        std::fwrite(line.data(), 1, line.size(), stdout);
        return std::fflush(stdout) == 0 ? 0 : 1;
    };
}

}  // namespace phasefusion::cli
