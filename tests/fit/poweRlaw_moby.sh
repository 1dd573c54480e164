#!/usr/bin/env bash
# Moby Dick word frequencies (R poweRlaw's data set `moby`, read from the installed package):
# fragfit's discrete pure power law must give poweRlaw's estimate_xmin (xmin = 7, as published
# by Clauset, Shalizi & Newman, SIAM Rev. 51, 661 (2009), Table 6.1) and its exponent to a
# small fraction of its error (1 %). Exit 77 (skipped) without Rscript or poweRlaw.
# Usage: poweRlaw_moby.sh FRAGFIT
set -euo pipefail
F=$1
command -v Rscript > /dev/null || { echo "Rscript not installed: skipped"; exit 77; }
Rscript -e 'suppressMessages(library(poweRlaw))' > /dev/null 2>&1 || { echo "R poweRlaw not installed: skipped"; exit 77; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
Rscript -e 'suppressMessages(library(poweRlaw)); data(moby); write(moby, commandArgs(TRUE)[1], ncolumns = 1)
  m <- displ$new(moby); e <- estimate_xmin(m, xmax = 1e9)
  cat(e$xmin, sprintf("%.8f", e$pars), "\n")' "$T/moby.txt" > "$T/ref"
read -r rx ra < "$T/ref"
"$F" fit "$T/moby.txt" --model powerlaw --csv "$T/fit.csv"
read -r tau err xmin < <(awk -F, '$2 == "powerlaw" {print $3, $4, $7}' "$T/fit.csv")
echo "poweRlaw: xmin = $rx, alpha = $ra; fragfit: xmin = $xmin, tau = $tau +- $err"
awk -v rx="$rx" -v ra="$ra" -v x="$xmin" -v t="$tau" -v e="$err" 'BEGIN {
  d = t - ra; if (d < 0) d = -d
  if (x != rx || rx != 7) { print "FAIL: xmin differs"; exit 1 }
  if (d > 0.01 * e) { print "FAIL: tau differs by more than 0.01 of its error"; exit 1 }
  print "OK" }'
