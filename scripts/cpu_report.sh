#!/usr/bin/env bash
# Sums and ranks the CPU log of scripts/cpu_launcher.sh (docs/build.md, "Measuring").
#   scripts/cpu_report.sh LOG [TOP]
# Prints the total CPU (user + sys) of compiles and links, then the TOP (default 20) commands
# by CPU: seconds, wall, kind (compile, pch, link), output file.
set -euo pipefail
log=$1
top=${2:-20}
awk -F'\t' -v top="$top" '
  {
    cpu = $1 + $2
    kind = "compile"
    if ($5 !~ / -c /) kind = "link"
    else if ($4 ~ /\.gch$/ || $4 ~ /cmake_pch/) kind = "pch"
    total[kind] += cpu; n[kind]++; all += cpu
    out = $4; sub(/.*CMakeFiles\//, "", out)
    printf "%.2f\t%.1f\t%s\t%s\n", cpu, $3, kind, out > "/dev/stderr"
  }
  END {
    for (k in total) printf "%-8s %4d commands %8.1f CPU s\n", k, n[k], total[k]
    printf "%-8s %4d commands %8.1f CPU s\n", "all", NR, all
  }' "$log" 2> >(sort -rn | head -n "$top" >&2)
sleep 0.2
