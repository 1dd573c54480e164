#!/usr/bin/env bash
# End-to-end checks through the programs, as a user runs them.
#   pipeline.sh scan  FRAGSCAN FRAGFIT DATA_DIR TMP_DIR
#   pipeline.sh scene FRAGSIM  FRAGFIT DATA_DIR TMP_DIR
set -euo pipefail
mode=$1; tool=$2; fragfit=$3; data=$4; tmp=$5/integration-$mode
rm -rf "$tmp"; mkdir -p "$tmp"
fail() { echo "FAIL: $*" >&2; exit 1; }

# Column value of the chosen model's row in a fragfit CSV: csv_chosen FILE COLUMN
csv_chosen() {
  awk -F, -v col="$2" 'NR == 1 { for (i = 1; i <= NF; i++) idx[$i] = i; next }
                        $idx["chosen"] == 1 { print $idx[col]; exit }' "$1"
}

case $mode in
  scan)
    # image -> table -> fit. The generator draws radii log-uniformly, so F(m) ~ m^-1 by
    # construction (data-samples/scans/README.md): the chosen fit must agree with tau = 1.
    "$tool" "$data/scans/scan_a.png" "$data/scans/scan_b.tif" "$data/scans/scan_c.jpg" \
      --sample-mass 0.0126 --out "$tmp/scans.h5" --csv "$tmp/scans.csv" --quiet
    [ -s "$tmp/scans.h5" ] || fail "fragscan wrote no table"
    "$fragfit" fit "$tmp/scans.h5" --csv "$tmp/fit.csv" > "$tmp/fit.txt"
    "$fragfit" fit "$tmp/scans.csv" --csv "$tmp/fit_from_csv.csv" > /dev/null
    tau=$(csv_chosen "$tmp/fit.csv" tau); err=$(csv_chosen "$tmp/fit.csv" tau_err)
    tau_csv=$(csv_chosen "$tmp/fit_from_csv.csv" tau)
    [ -n "$tau" ] || fail "no chosen model in $tmp/fit.csv"
    awk -v t="$tau" -v e="$err" 'BEGIN { exit !(e > 0 && (t - 1) ^ 2 <= (3 * e) ^ 2) }' ||
      fail "scan fit tau = $tau +- $err is not within 3 sigma of the generator's tau = 1"
    [ "$tau" = "$tau_csv" ] || fail "HDF5 and CSV tables fit differently: $tau vs $tau_csv"
    echo "scan -> table -> fit: tau = $tau +- $err (generator: 1)"
    ;;
  scene)
    # scene -> table -> fit: the smoke scene's run file is a fragment table fragfit reads.
    "$tool" run "$data/scenes/smoke.toml" --out "$tmp/run.h5" > "$tmp/run.txt"
    [ -s "$tmp/run.h5" ] || fail "fragsim wrote no run file"
    "$tool" info "$tmp/run.h5" > "$tmp/info.txt"
    grep -qi "fragment" "$tmp/info.txt" || fail "fragsim info printed no fragment summary"
    # A fit of a handful of fragments may be unusable, but it must say so and not crash.
    "$fragfit" fit "$tmp/run.h5" --csv "$tmp/fit.csv" > "$tmp/fit.txt"
    [ "$(wc -l < "$tmp/fit.csv")" -ge 2 ] || fail "fragfit wrote no result row for the run file"
    "$fragfit" compare "$tmp/run.h5" "$data/tables/shear_plastic_tau1.25.h5" --out "$tmp/compare" > /dev/null
    [ -s "$tmp/compare/compare.md" ] && [ -s "$tmp/compare/compare.csv" ] ||
      fail "fragfit compare wrote no side-by-side table"
    echo "scene -> table -> fit: ok ($(grep -c . "$tmp/fit.csv") rows)"
    ;;
  *) fail "unknown mode $mode" ;;
esac
