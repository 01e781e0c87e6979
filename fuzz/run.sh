#!/usr/bin/env bash
# Runs one fuzz target for SECONDS (default 600) on one core, from a seeded corpus.
#   fuzz/run.sh params [SECONDS]
# Needs cargo-fuzz (`cargo install cargo-fuzz`). On a stable toolchain the nightly flags
# cargo-fuzz passes are allowed by RUSTC_BOOTSTRAP=1. `-s none`: mclab's only unsafe code is
# the guarded calls into its vector copies, so AddressSanitizer would only slow the search;
# debug assertions and overflow checks stay on (cargo-fuzz's default).
set -euo pipefail
cd "$(dirname "$0")"
target=${1:?usage: fuzz/run.sh TARGET [SECONDS]   (targets: params cli scene spec part images values harness)}
seconds=${2:-600}
./seed.sh > /dev/null
mkdir -p "artifacts/$target"
RUSTC_BOOTSTRAP=1 cargo fuzz run -s none "$target" "corpus/$target" -- \
    -max_total_time="$seconds" -max_len=4096 -timeout=10 \
    -artifact_prefix="artifacts/$target/"
