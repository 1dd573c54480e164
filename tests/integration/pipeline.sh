#!/usr/bin/env bash
# End-to-end checks through the programs, as a user runs them.
#   pipeline.sh scan  FRAGSCAN FRAGFIT DATA_DIR TMP_DIR
#   pipeline.sh scene FRAGSIM  FRAGFIT DATA_DIR TMP_DIR
#   pipeline.sh vscan FRAGSIM  FRAGFIT DATA_DIR TMP_DIR FRAGSCAN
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
  vscan)
    # simulation -> virtual scanner -> fragscan: every fragment drawn is found once, and the sum
    # of w^(3/2) of the scanned areas is within 1 % of the exact projections' (the scanner step
    # itself adds no mass error; what w^(3/2) does to the masses is the check's result)
    fragscan=$6
    "$tool" run "$data/scenes/tension.toml" --set sample.target_particles=300 --set impact.velocity=300 \
      --set integration.max_time=6e-5 --set output.progress=false --out "$tmp/run.h5" > "$tmp/run.txt"
    value() { awk -F, -v k="$2" '$1 == k { print $2 }' "$1/check.csv"; }
    for variant in clean effects; do
      if [ $variant = clean ]; then
        args=(--dpi 1200 --page 100x100)
      else  # 16-bit TIFF, blur, noise, gradient, dust and touching pairs
        args=(--dpi 1200 --page 100x100 --format tiff --bits 16 --blur 0.7 --noise 0.005 --gradient 0.1 --dust 30 --touching 0.2 --seed 5)
      fi
      "$tool" scan "$tmp/run.h5" "${args[@]}" --out "$tmp/pages-$variant" > "$tmp/scan-$variant.txt"
      "$tool" scan-check "$tmp/pages-$variant" --fragscan "$fragscan" --bootstrap 0 --no-plots \
        --out "$tmp/check-$variant" > "$tmp/check-$variant.txt"
      c=$tmp/check-$variant
      drawn=$(value "$c" fragments_drawn); one=$(value "$c" one_to_one); merged=$(value "$c" merged)
      spurious=$(value "$c" spurious); missed=$(value "$c" missed); ratio=$(value "$c" w32_sum_ratio)
      [ "$drawn" -ge 30 ] || fail "$variant: only $drawn fragments drawn"
      pairs=$(awk -F': ' '/^# touching_pairs:/ { print $2 }' "$tmp/pages-$variant/truth.csv")
      [ "$one" -eq $((drawn - 2 * pairs)) ] && [ "$merged" -eq $((2 * pairs)) ] ||
        fail "$variant: $one one-to-one and $merged merged of $drawn fragments ($pairs touching pairs)"
      [ "$spurious" -eq 0 ] && [ "$missed" -eq 0 ] || fail "$variant: $spurious spurious, $missed missed fragments"
      awk -v r="$ratio" 'BEGIN { exit !(r > 0.99 && r < 1.01) }' ||
        fail "$variant: sum w^(3/2) scanned / exact = $ratio, not within 1 %"
      echo "scene -> virtual scan ($variant) -> fragscan: $one of $drawn one-to-one, $merged merged, sum w^1.5 ratio $ratio"
    done
    ;;
  *) fail "unknown mode $mode" ;;
esac
