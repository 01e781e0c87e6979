#!/usr/bin/env bash
# Installs the peers that benches/peers/*.py measure mclab against: NumPy and Mitsuba 3 from
# PyPI, and the LLVM library that Mitsuba's LLVM variants load (Debian's libllvm19).
# Needed only for the side-by-side comparisons in docs/performance.md, not for the tests.
set -euo pipefail
python3 -m pip install --quiet numpy mitsuba
if ! ldconfig -p | grep -q 'libLLVM-19\|libLLVM.so.19'; then
    sudo_cmd=()
    [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get install -y libllvm19 || {
        "${sudo_cmd[@]}" apt-get update && "${sudo_cmd[@]}" apt-get install -y libllvm19
    }
fi
python3 -c "import numpy, mitsuba as mi; mi.set_variant('llvm_ad_rgb'); print('numpy', numpy.__version__, '· mitsuba', mi.__version__, '(llvm_ad_rgb)')"
