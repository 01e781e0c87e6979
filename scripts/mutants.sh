#!/usr/bin/env bash
# Mutation testing of one folder with the tests that cover it (docs/testing.md).
#
#   scripts/mutants.sh GROUP [SHARD] [-- CARGO-MUTANTS-ARGS...]
#
# GROUP is one of stats, chi2, quadrature, verdict, estimator, warp-pdf (below); SHARD is
# `k/n` (default: all mutants of the group). Arguments after `--` go to cargo mutants
# (`--list`, `--re 'mean_verdict'`, ...). To run some files of the group, set FILES (below): a
# `--file` there adds a file to the group's, as cargo mutants takes the union of its `--file`s.
#
# Each group runs in two tiers, into ../mutants-out/GROUP/{unit,full}/mutants.out (outside
# the worktree; MUTANTS_OUT overrides ../mutants-out):
#   unit  the group's unit tests only (`cargo test --lib -- FILTER`): one test binary to
#         build and a few seconds of tests per mutant;
#   full  the survivors of the unit tier again (`--iterate` on a copy of the unit tier's
#         results), with the integration tests that cover the group added; a mutant is
#         missed only if it survives both: full/mutants.out/missed.txt.
# TIERS=unit or TIERS=full runs one tier alone; ITERATE=1 makes the unit tier skip the
# mutants an earlier run into the same directory caught (`--iterate`), to re-test only the
# missed ones after tests were added.
#
# The mutants are built in a copy of the worktree at a fixed path (MUTANTS_LAB, default
# /tmp/mclab-mutants-lab) with `--in-place`, and one target directory (MUTANTS_TARGET_DIR,
# default ../mutants-target): with the path fixed, cargo's incremental cache of the crate
# survives from run to run, so only the mutated code is recompiled. The copy is refreshed
# from the worktree (its git-tracked and new files) at the start of each run; the worktree
# itself is never mutated.
#
# The machine is shared (2 cores): everything runs under `nice -n 19` with one job (an
# in-place run builds and tests one mutant at a time: `--jobs 1`), and a
# mutant counts as a timeout only beyond the generous limits of .mutants.toml. Too slow for
# CI; run by hand.
set -euo pipefail
cd "$(dirname "$0")/.."
group=${1:?GROUP: stats | chi2 | quadrature | verdict | estimator | warp-pdf}
shift
shard=
if [[ $# -gt 0 && $1 != -- ]]; then
  shard=$1
  shift
fi
if [[ $# -gt 0 && $1 == -- ]]; then shift; fi

# files: what is mutated; filter: the unit tests (module path prefixes) of the unit tier;
# tests: the integration test binaries added in the full tier.
re=()
case $group in
  stats)
    # The verdict statistics: moments, the mean test, variance intervals, Šidák, the trend
    # test, KS, efficiency.
    files=(src/stats/moments.rs src/stats/mean_test.rs src/stats/variance_ci.rs
      src/stats/sidak.rs src/stats/trend.rs src/stats/ks.rs src/stats/efficiency.rs)
    filter=stats::
    tests=(verdicts harness_validity estimator_variance estimator_extremes estimator_unbiased
      replicates check_values compare)
    ;;
  chi2)
    # The chi-square engine: domains and charts, binning, pooling, the warp test on them.
    # (tests/warp_chi2.rs, about 100 s, is left out of the per-mutant subset.)
    files=(src/stats/chi2.rs src/stats/chart.rs src/harness/warp_test.rs)
    filter=
    tests=(chi2_engine warp_chi2_extremes warp_mutants harness_validity check_samples
      harness_api)
    ;;
  quadrature)
    # Cell probabilities by adaptive cubature.
    files=(src/stats/quadrature.rs)
    filter=stats::
    tests=(chi2_engine warp_chi2_extremes warp_mutants check_samples)
    ;;
  verdict)
    # The verdict on a finished run, the sample loop's report, the rare-branch bound of MIS
    # and the variance bound of the spanning point sets (`variance_factor`, the one function
    # of src/points/spanning.rs the verdict reads; the rest of that file makes the points).
    files=(src/estimator/verdict.rs src/estimator/run.rs src/estimator/rare_branch.rs
      src/points/spanning.rs)
    filter="estimator:: points::spanning::"
    tests=(verdicts verdict_rare_branch spanning estimator_variance estimator_extremes
      estimator_unbiased replicates check_values harness_validity)
    re=(--re '^src/estimator/|^src/points/spanning\.rs:.*variance_factor')
    ;;
  estimator)
    # Techniques, single-technique and MIS estimators, their batch kernels, lines and
    # lobes. The kernels' unit tests compare each batch with the scalar path bit for bit;
    # estimator_batch does it through the catalog.
    files=(src/estimator/mod.rs src/estimator/technique.rs src/estimator/single.rs
      src/estimator/mis.rs src/estimator/kernel.rs src/estimator/line.rs
      src/estimator/lobe.rs)
    filter=estimator::
    tests=(estimator_unbiased estimator_variance estimator_extremes estimator_techniques
      estimator_batch replicates cases_exact)
    ;;
  warp-pdf)
    # The densities of the warps: functions whose name contains `pdf`.
    files=(src/warp/*.rs)
    filter=warp::
    tests=(warp_properties_geometric warp_properties_tabular warp_mutants warp_batch
      chi2_engine)
    re=(--re pdf)
    ;;
  *)
    echo "GROUP: unknown group '$group'; allowed: stats, chi2, quadrature, verdict, estimator, warp-pdf" >&2
    exit 2
    ;;
esac

out=$(realpath -m "${MUTANTS_OUT:-../mutants-out}/$group")
lab=$(realpath -m "${MUTANTS_LAB:-/tmp/mclab-mutants-lab}")
CARGO_TARGET_DIR=$(realpath -m "${MUTANTS_TARGET_DIR:-../mutants-target}")
export CARGO_TARGET_DIR
mkdir -p "$out" "$lab"
# One run at a time per copy: a second run (even `-- --list`) would refresh the copy from
# the worktree while the first has a mutant written into it, putting the original back
# under the first run's build and making that mutant look missed.
exec 9>"$lab.lock"
if ! flock -n 9; then
  echo "MUTANTS_LAB: $lab is in use by another run of this script; wait for it, or set MUTANTS_LAB and MUTANTS_TARGET_DIR to another copy" >&2
  exit 2
fi
# The tracked and new files of the worktree (not target/, not git's own files). Only files
# whose content differs are copied, and with a new modification time: a file a mutant
# touched is then newer than the build of that mutant, so cargo rebuilds it (copying with
# the worktree's older time would leave the mutated build "fresh").
git ls-files -z --cached --others --exclude-standard >"$lab.files"
while IFS= read -r -d '' f; do
  if [[ -f $f ]] && ! cmp -s "$f" "$lab/$f"; then install -D -m "$(stat -c %a "$f")" "$f" "$lab/$f"; fi
done <"$lab.files"
# Files gone from the worktree go from the copy too.
(cd "$lab" && find . -type f -printf '%P\0') | sort -z >"$lab.have"
sort -z "$lab.files" | comm -z -23 "$lab.have" - | (cd "$lab" && xargs -0 -r rm -f --)
rm -f "$lab.files" "$lab.have"

common=(--config .mutants.toml --in-place "${re[@]}")
# FILES="a.rs b.rs" narrows the run to some files of the group.
if [[ -n ${FILES:-} ]]; then read -ra files <<<"$FILES"; fi
for f in "${files[@]}"; do common+=(--file "$f"); done
if [[ -n $shard ]]; then common+=(--shard "$shard"); fi

# The test targets go to every cargo invocation (`--cargo-arg`), so the build of each
# mutant links only the test binaries that run.
unit=(--cargo-arg=--lib)
if [[ ${ITERATE:-} == 1 ]]; then unit+=(--iterate); fi
# FILTER may hold several module prefixes, separated by spaces (cargo test runs a test
# that matches any of them).
if [[ -n $filter ]]; then
  unit+=(--cargo-test-arg=--)
  for f in $filter; do unit+=("--cargo-test-arg=$f"); done
fi
full=(--iterate --cargo-arg=--lib)
for t in "${tests[@]}"; do full+=(--cargo-arg=--test="$t"); done

cd "$lab"
for tier in ${TIERS:-unit full}; do
  case $tier in
    unit) args=("${common[@]}" --output "$out/unit" "${unit[@]}") ;;
    full)
      # The unit tier's outcomes seed the full tier's --iterate.
      rm -rf "$out/full"
      mkdir -p "$out/full"
      if [[ -d $out/unit/mutants.out ]]; then cp -a "$out/unit/mutants.out" "$out/full/"; fi
      args=("${common[@]}" --output "$out/full" "${full[@]}")
      ;;
    *) echo "TIERS: unknown tier '$tier'; allowed: unit, full" >&2; exit 2 ;;
  esac
  echo "== $group: $tier tier" >&2
  # cargo mutants exits 2 when mutants are missed, 3 on timeouts: not an error of the run.
  nice -n 19 cargo mutants "${args[@]}" "$@" || rc=$?
  case ${rc:-0} in 0 | 2 | 3) ;; *) exit "$rc" ;; esac
  unset rc
done
