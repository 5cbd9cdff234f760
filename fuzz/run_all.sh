#!/usr/bin/env bash
# Runs fuzz targets one after another on their corpora (fuzz/make_corpus.sh first) and prints one
# summary line per target: executions, seconds, corpus files/bytes, crash/leak/timeout artifacts.
#
#   fuzz/run_all.sh [-r RUNS] [-t MAX_SECONDS] [TARGET...]     default: 1000000 runs, 600 s cap, all
#   BUILD=... overrides build-fuzz; logs and artifacts go to BUILD/fuzz-runs/<target>/
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
build=${BUILD:-$(dirname "$here")/build-fuzz}
runs=1000000
cap=600
while getopts "r:t:" opt; do
    case $opt in
        r) runs=$OPTARG ;;
        t) cap=$OPTARG ;;
        *) exit 2 ;;
    esac
done
shift $((OPTIND - 1))
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(npy tsv texts rigmap config bundle bvh tokenizer timeline generate)

export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
for t in "${targets[@]}"; do
    exe=$build/fuzz/fuzz_$t
    corpus=$build/corpus/$t
    logdir=$build/fuzz-runs/$t
    mkdir -p "$logdir/artifacts"
    extra=()
    [[ $t == bvh ]] && extra+=(-max_len=65536)
    start=$(date +%s)
    "$exe" "$corpus" -runs="$runs" -max_total_time="$cap" -rss_limit_mb=2048 -timeout=10 \
        -artifact_prefix="$logdir/artifacts/" -print_final_stats=1 "${extra[@]}" > "$logdir/log.txt" 2>&1
    rc=$?
    secs=$(($(date +%s) - start))
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$logdir/log.txt" | grep -o '[0-9]*$' | tail -1)
    files=$(find "$corpus" -type f | wc -l)
    bytes=$(find "$corpus" -type f -exec cat {} + | wc -c)
    arts=$(find "$logdir/artifacts" -type f | xargs -r -n1 basename | tr '\n' ' ')
    printf '%-7s rc=%d execs=%s secs=%d corpus=%d files/%d bytes artifacts=[%s]\n' \
        "$t" "$rc" "${execs:-?}" "$secs" "$files" "$bytes" "$arts" | tee -a "$build/fuzz-runs/summary.txt"
done
