#pragma once

// The benchmark programs' command line: --threads N, --quick, --help. Unknown arguments are an
// error (exit 2) rather than silently measuring something other than what was asked.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace phasefusion::bench {

struct BenchArgs {
    int threads = 0;  // 0: the program's default
    bool quick  = false;
};

// `usage` is the text --help prints (one line per option after the first).
inline BenchArgs parse_bench_args(int argc, char** argv, const char* usage, bool has_quick) {
    BenchArgs a;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            std::printf("%s", usage);
            std::exit(0);
        } else if (arg == "--threads" && i + 1 < argc) {
            char* end    = nullptr;
            const long n = std::strtol(argv[++i], &end, 10);
            if (*end != '\0' || n < 1 || n > 256) {
                std::fprintf(stderr, "%s: --threads needs a whole number in [1, 256], not '%s'\n", argv[0],
                             argv[i]);
                std::exit(2);
            }
            a.threads = static_cast<int>(n);
        } else if (arg == "--quick" && has_quick) {
            a.quick = true;
        } else {
            std::fprintf(stderr, "%s: unknown argument '%s' (see --help)\n", argv[0], arg.c_str());
            std::exit(2);
        }
    }
    return a;
}

}  // namespace phasefusion::bench
