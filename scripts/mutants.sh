#!/usr/bin/env bash
# Mutation testing of one folder with the tests that cover it (docs/testing.md).
#
#   scripts/mutants.sh GROUP [SHARD] [OUT]
#
# GROUP is one of stats, chi2, estimator, warp-pdf (below); SHARD is `k/n` (default: all);
# OUT is the directory that receives mutants.out/ (default: ../mutants-out/GROUP, outside
# the worktree). Further arguments after OUT are passed to cargo mutants (`--list`,
# `--iterate`, `-j 2`, ...). Too slow for CI; run by hand.
set -euo pipefail
cd "$(dirname "$0")/.."
group=${1:?GROUP: stats | chi2 | estimator | warp-pdf}
shard=${2:-}
out=${3:-../mutants-out/$group}
shift $(($# < 3 ? $# : 3))

case $group in
  stats)
    # The verdict statistics: moments, the mean test, variance intervals, Šidák, the trend
    # test, KS, efficiency, and the estimator's verdict on a finished run.
    files=(src/stats/mean_test.rs src/estimator/verdict.rs src/stats/efficiency.rs
      src/stats/variance_ci.rs src/stats/sidak.rs src/stats/trend.rs src/stats/moments.rs
      src/stats/ks.rs)
    tests=(verdicts chi2_engine harness_validity estimator_variance estimator_extremes
      estimator_unbiased replicates check_values warp_mutants)
    ;;
  chi2)
    # The chi-square engine: charts, binning, pooling, cell probabilities by cubature.
    # (tests/warp_chi2.rs, about 100 s, is left out of the per-mutant subset.)
    files=(src/stats/chi2.rs src/stats/quadrature.rs src/stats/chart.rs)
    tests=(chi2_engine warp_chi2_extremes warp_mutants harness_validity check_samples
      harness_api)
    ;;
  estimator)
    # Techniques, single-technique and MIS estimators, the sample loop.
    files=(src/estimator/mod.rs src/estimator/technique.rs src/estimator/single.rs
      src/estimator/mis.rs src/estimator/run.rs src/estimator/line.rs src/estimator/lobe.rs)
    tests=(estimator_unbiased estimator_variance estimator_extremes estimator_techniques
      replicates cases_exact)
    ;;
  warp-pdf)
    # The densities of the warps: functions whose name contains `pdf`.
    files=(src/warp/*.rs)
    tests=(warp_properties_geometric warp_properties_tabular warp_mutants warp_batch
      chi2_engine)
    set -- --re pdf "$@"
    ;;
  *)
    echo "unknown group $group (stats | chi2 | estimator | warp-pdf)" >&2
    exit 2
    ;;
esac

# The test targets go to every cargo invocation (`--cargo-arg`), so the build of each
# mutant links only the test binaries that run, not all of tests/.
args=(--config .mutants.toml --output "$out" --cargo-arg=--lib)
for f in "${files[@]}"; do args+=(--file "$f"); done
for t in "${tests[@]}"; do args+=(--cargo-arg=--test="$t"); done
if [[ -n $shard ]]; then args+=(--shard "$shard"); fi
# One target directory for every run, outside the worktree (seed it with
# `cp -a target/mutants "$CARGO_TARGET_DIR"/` after `cargo test --profile mutants --no-run`
# to skip the first build of the dependencies). Builds in it take cargo's lock one at a
# time, so the default is one job.
export CARGO_TARGET_DIR=${MUTANTS_TARGET_DIR:-$PWD/../mutants-target}
mkdir -p "$out"
exec cargo mutants "${args[@]}" "$@"
