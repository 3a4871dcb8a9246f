#!/usr/bin/env bash
# The main job: the paper's case study (§6.2) end to end.
#   scripts/demo.sh BUILD_DIR SCENARIO OUT_DIR
# Allocation (distributed search with the operator's script) and, where the build has it,
# execution in the physics-backed simulation; outputs in OUT_DIR.
set -euo pipefail
build=${1:-build}
scenario=${2:-scenarios/data/case-study.json}
out=${3:-out/case-study}
tstsim="$build/bin/tstsim"
mkdir -p "$out"
"$tstsim" validate "$scenario"
if "$tstsim" run --help >/dev/null 2>&1; then
  "$tstsim" run "$scenario" --out "$out"
else
  "$tstsim" allocate "$scenario" --out "$out"
fi
echo "outputs in $out/"
ls -l "$out"
