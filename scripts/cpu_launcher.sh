#!/usr/bin/env bash
# Compiler and linker launcher that measures each command's CPU (docs/build.md, "Measuring").
#   cmake -DCMAKE_CXX_COMPILER_LAUNCHER=$PWD/scripts/cpu_launcher.sh \
#         -DCMAKE_CXX_LINKER_LAUNCHER=$PWD/scripts/cpu_launcher.sh ...
# Runs the command under /usr/bin/time and appends one tab-separated line to $TSTSIM_CPU_LOG
# (default /tmp/tstsim-cpu.log): user s, sys s, wall s, the output file (-o), the command.
# scripts/cpu_report.sh sums and ranks the lines.
set -u
log=${TSTSIM_CPU_LOG:-/tmp/tstsim-cpu.log}
out=""
prev=""
for a in "$@"; do
  [ "$prev" = "-o" ] && out=$a
  prev=$a
done
t=$(mktemp)
/usr/bin/time -f '%U %S %e' -o "$t" "$@"
rc=$?
read -r u s e < <(tail -n 1 "$t")
rm -f "$t"
printf '%s\t%s\t%s\t%s\t%s\n' "$u" "$s" "$e" "$out" "$*" >> "$log"
exit $rc
