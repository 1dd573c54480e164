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
# fragfit's chosen model from its CSV (columns by name, not by the printed table's layout)
chosen() { awk -F, -v want="$2" 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  $col["chosen"] == 1 { n = split(want, w, " "); for (i = 1; i <= n; i++) printf "%s ", $col[w[i]]; print "" }' "$1"; }
command -v plfit > /dev/null || { echo "plfit not installed (apt-get install plfit): only fragfit runs" >&2; }

echo "# 1. pure power law tau = 1.9, xmin by KS scan, one fit"
printf "%8s %-8s %10s %12s %8s\n" n program tau xmin seconds
for n in 1000 5000 100000; do
  "$G" export --n "$n" --seed 1 --out "$T/pl_$n.txt" > /dev/null
  s=$(secs "$F" fit "$T/pl_$n.txt" --model powerlaw --continuous --csv "$T/f.csv")
  read -r tau xmin < <(chosen "$T/f.csv" "tau xmin")
  printf "%8s %-8s %10s %12s %8s\n" "$n" fragfit "$tau" "$xmin" "$s"
  if command -v plfit > /dev/null; then
    s=$(secs plfit -b -c "$T/pl_$n.txt")
    read -r tau xmin < <(awk '{print $3, $4}' "$T/out")
    printf "%8s %-8s %10s %12s %8s\n" "$n" plfit "$tau" "$xmin" "$s"
  fi
done

echo
echo "# 2. goodness-of-fit p-value by semi-parametric bootstrap with about 1000 resamples, n = 5000"
s=$(secs "$F" fit "$T/pl_5000.txt" --model powerlaw --continuous --gof 1000 --threads 2 --csv "$T/f.csv")
printf "%-8s p = %-8s %8s s\n" fragfit "$(chosen "$T/f.csv" p_value)" "$s"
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

if command -v Rscript > /dev/null && Rscript -e 'library(poweRlaw)' > /dev/null 2>&1; then
  echo
  echo "# 4. R poweRlaw on the same samples (conpl, estimate_xmin, bootstrap with 4 resamples on 2 threads)"
  "$G" export --n 5000 --seed 1 --out "$T/pl_5000.txt"
  awk '{print $1 * 1e6}' "$T/pl_5000.txt" > "$T/pl_5000_micro.txt"
  "$F" fit "$T/pl_5000_micro.txt" --model powerlaw --continuous --csv "$T/f.csv" > /dev/null
  read -r tau xmin < <(chosen "$T/f.csv" "tau xmin")
  echo "fragfit, masses x 1e6: tau = $tau, xmin = $xmin"
  cat > "$T/p.R" <<'RS'
suppressMessages(library(poweRlaw))
fit1 <- function(f) {
  x <- scan(f, quiet = TRUE, comment.char = "#")
  m <- conpl$new(x)
  t0 <- proc.time()[["elapsed"]]
  e <- estimate_xmin(m)
  t1 <- proc.time()[["elapsed"]]
  m$setXmin(e)
  cat(sprintf("poweRlaw %-16s n = %d alpha = %.5f xmin = %.6g KS = %.4f  xmin scan %.2f s\n",
              basename(f), length(x), m$pars, m$xmin, e$gof, t1 - t0))
  m
}
args <- commandArgs(TRUE)
m <- fit1(args[1])
t0 <- proc.time()[["elapsed"]]
b <- bootstrap(m, no_of_sims = 4, threads = 2)
cat(sprintf("poweRlaw bootstrap: %.2f s per resample\n", (proc.time()[["elapsed"]] - t0) / 4))
invisible(fit1(args[2]))
invisible(fit1(args[3]))
RS
  Rscript "$T/p.R" "$T/pl_5000.txt" "$T/tr.txt" "$T/pl_5000_micro.txt" 2>&1
fi
