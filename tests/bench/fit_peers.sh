#!/usr/bin/env bash
# fragfit beside plfit (Debian package plfit) on the same samples, in the same run.
# Usage: bash tests/bench/fit_peers.sh [BUILD_DIR]   (needs: apt-get install plfit)
set -euo pipefail
B=${1:-build}
F=$B/fit/fragfit
G=$B/tests/bench/bench_fit
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
TIMEFORMAT='%R'
secs() { { time "$@" > "$T/out" 2>&1; } 2> "$T/time"; cat "$T/time"; }
command -v plfit > /dev/null || { echo "plfit not installed (apt-get install plfit): only fragfit runs" >&2; }

echo "# 1. pure power law tau = 1.9, xmin by KS scan, one fit"
printf "%8s %-8s %10s %12s %8s\n" n program tau xmin seconds
for n in 1000 5000 100000; do
  "$G" export --n "$n" --seed 1 --out "$T/pl_$n.txt" > /dev/null
  s=$(secs "$F" fit "$T/pl_$n.txt" --model powerlaw --continuous)
  read -r tau xmin < <(awk '/powerlaw \*/ {print $4, $7}' "$T/out")
  printf "%8s %-8s %10s %12s %8s\n" "$n" fragfit "$tau" "$xmin" "$s"
  if command -v plfit > /dev/null; then
    s=$(secs plfit -b -c "$T/pl_$n.txt")
    read -r tau xmin < <(awk '{print $3, $4}' "$T/out")
    printf "%8s %-8s %10s %12s %8s\n" "$n" plfit "$tau" "$xmin" "$s"
  fi
done

echo
echo "# 2. goodness-of-fit p-value by semi-parametric bootstrap with about 1000 resamples, n = 5000"
s=$(secs "$F" fit "$T/pl_5000.txt" --model powerlaw --continuous --gof 1000 --threads 2)
printf "%-8s p = %-8s %8s s\n" fragfit "$(awk '/powerlaw \*/ {print $11}' "$T/out")" "$s"
if command -v plfit > /dev/null; then
  s=$(secs plfit -b -c -p exact -e 0.0158 -s 1 "$T/pl_5000.txt")
  printf "%-8s p = %-8s %8s s\n" plfit "$(awk '{print $7}' "$T/out")" "$s"
fi

echo
echo "# 3. tau = 1.0 with a hard upper cutoff at 1e4 (the known failure of the peers), n = 5000"
"$F" generate --kind truncated --tau 1.0 --xmax 1e4 --n 5000 --seed 2 --out "$T/tr.txt" > /dev/null
"$F" fit "$T/tr.txt" | grep -E "\*|verdict"
if command -v plfit > /dev/null; then
  echo "plfit: $(plfit -b -c "$T/tr.txt")   (columns: file type alpha xmin L D p)"
fi
