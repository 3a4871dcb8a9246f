#!/usr/bin/env bash
# The main job: the paper's case study (§6.2) end to end.
#   scripts/demo.sh BUILD_DIR SCENARIO OUT_DIR
set -euo pipefail
build=${1:-build}
scenario=${2:-scenarios/data/case-study.json}
out=${3:-out/case-study}
tstsim="$build/bin/tstsim"
mkdir -p "$out"
echo "tstsim: no allocation stage exists yet; running the benchmarks that do exist."
"$tstsim" bench des
