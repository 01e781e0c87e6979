#!/usr/bin/env bash
# Seeds fuzz/corpus/<target>/ (ignored by git) with valid inputs: the shipped scenes and
# specs, every warp with typical parameters, and example command lines. libFuzzer mutates
# from these; without them it must first discover TOML and the argument grammar.
set -euo pipefail
cd "$(dirname "$0")"
root=..
mkdir -p corpus/params corpus/cli corpus/scene corpus/spec corpus/part
for f in "$root"/experiments/scenes/*.toml; do cp "$f" corpus/scene/; done
printf '%s\0light.radius=0.05\0camera.width=16' "$(cat "$root/experiments/scenes/shadow.toml")" \
    > corpus/scene/shadow-with-sets
for f in "$root"/experiments/*.toml; do cp "$f" corpus/spec/; done
# params: first byte = warp index in the catalog, then key=value lines.
params=(
    "radius=0.5" "radius=2" "center=0,0,1\nnormal=0,1,1\nradius=0.3" "" "center=1,2,3\nradius=0.1"
    "" "" "" "exponent=20\naxis=1,0,1" "cos_theta_max=-0.5"
    "vertices=0,0,0;1,0,0;0,1,0" "center=0,0,1\nedge_u=1,0,0\nedge_v=0,2,0"
    "center=0,0,3\nradius=1" "vertices=-1,-1,1;1,-1,1;0,1,1" "center=0,0,1\nedge_u=2,0,0\nedge_v=0,1,0"
    "a=0\nb=1" "radius=3" "rate=2\nx_max=1" "values=1,0,3\nmin=-1\nmax=2"
    "values=1,2,3,4,5,6\nnu=3\nnv=2" "weights=1,0,2"
)
for i in "${!params[@]}"; do
    { printf "\\x$(printf %02x "$i")"; printf "${params[$i]}"; } > "corpus/params/warp-$i"
done
printf 'sample\0uniform-cone\0-n\00010\0--seed\0001\0--param\0cos_theta_max=0.5' > corpus/cli/sample
printf 'warp-test\0--all\0--samples\0001000\0--json' > corpus/cli/warp-test
printf 'render\0experiments/scenes/shadow.toml\0--integrator\0mis\0--spp\0004\0--set\0light.radius=0.1\0--out\0x.pfm\0--region\0000,0,8,8' \
    > corpus/cli/render
printf 'run\0experiments/convergence.toml\0--out\0dir\0--quick\0--json' > corpus/cli/run
printf 'list\0--json' > corpus/cli/list
# images: a grey PFM, an RGB PFM, and (when the mclab binary is built) an EXR render.
mkdir -p corpus/images corpus/values
printf 'Pf\n2 1\n-1\n\x00\x00\x80\x3f\x00\x00\x00\x40' > corpus/images/grey.pfm
printf 'PF\n1 1\n1\n\x3f\x80\x00\x00\x00\x00\x00\x00\x40\x00\x00\x00' > corpus/images/rgb.pfm
if [ -x "$root/target/release/mclab" ]; then
    (cd "$root" && target/release/mclab render experiments/scenes/shadow.toml --integrator nee \
        --spp 1 --set camera.width=4 --set camera.height=4 --out fuzz/corpus/images/r.exr > /dev/null)
fi
# values: one number a line, a CSV with a value column.
printf '0.5\n1.5\n# comment\n\n2e-3\n' > corpus/values/plain
printf 'i,value\n0,0.25\n1,0.75\n' > corpus/values/csv
# The adversarial probe's command lines (output targets, sizes): they parse; what they do
# is checked by tests/bad_input.rs.
printf 'merge\0parts/part-1-of-2.json\0parts/part-2-of-2.json\0--out\0parts/part-1-of-2.json' > corpus/cli/merge-onto-input
printf 'render\0s.toml\0--integrator\0mis\0--spp\00018446744073709551615\0--shard\0001/2\0--out\0x.pfm' > corpus/cli/render-spp-max
printf 'warp-test\0uniform-sphere\0--samples\0001000000000' > corpus/cli/warp-test-1e9
# part: the crafted parts (sizes beyond memory, tampered moments, a small valid render).
for f in regressions/part/*.json; do cp "$f" corpus/part/; done
for f in regressions/spec/*.toml; do cp "$f" corpus/spec/; done
# harness: a domain byte, then a sample dump (its lines double as a child's answer).
mkdir -p corpus/harness
printf '\x03x,y,pdf\n0.1,0.2,0.3183\n-0.5,0.5,0.3183\n' > corpus/harness/disk-dump
printf '\x01x,y,z,pdf\n0,0,1,0.3183\n0.6,0,0.8,0.2546\n' > corpus/harness/hemisphere-dump
printf '\x08k,pdf\n0,0.25\n3,0.25\n' > corpus/harness/discrete-dump
printf '\x1b0.1 0.2 0.9 0.28\n0.3 nan 0.1 inf\n' > corpus/harness/answer-4-fields
echo "seeded: $(ls corpus/params | wc -l) params, $(ls corpus/cli | wc -l) cli, $(ls corpus/scene | wc -l) scene, $(ls corpus/spec | wc -l) spec, $(ls corpus/part | wc -l) part, $(ls corpus/images | wc -l) images, $(ls corpus/values | wc -l) values, $(ls corpus/harness | wc -l) harness"
