#!/usr/bin/env bash
# Two builds of feature_throughput_bench side by side, interleaved run by run (docs/BENCHMARKS.md,
# "Features, round 2"): Containers (48 shapes) and Trees (24), 1 and 2 workers, llvmpipe's LP_NUM_THREADS
# unset / 0 / 2, each the best of 3 rounds. Usage: bench/feature_throughput_compare.sh BEFORE_DIR AFTER_DIR
# [REPEATS]; each *_DIR holds a feature_throughput_bench. Prints one line a run, "<dir name> rep<i> req=<LP>".
set -euo pipefail
before=$1 after=$2 repeats=${3:-2}
export PROCSPACE_CACHE_DIR=${PROCSPACE_CACHE_DIR:-/tmp/procspace-feature-throughput}
for rep in $(seq "$repeats"); do
  for model in containers trees; do
    shapes=48
    [ "$model" = trees ] && shapes=24
    for threads in 1 2; do
      for lp in unset 0 2; do
        for dir in "$before" "$after"; do
          if [ "$lp" = unset ]; then
            out=$(env -u LP_NUM_THREADS "$dir/feature_throughput_bench" "$model" "$shapes" "$threads" 3)
          else
            out=$(LP_NUM_THREADS=$lp "$dir/feature_throughput_bench" "$model" "$shapes" "$threads" 3)
          fi
          echo "$(basename "$dir") rep$rep req=$lp $out"
        done
      done
    done
  done
done
