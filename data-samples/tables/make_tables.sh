#!/usr/bin/env bash
# Regenerates the sample fragment tables with fragfit's seeded generator.
# Usage: bash data-samples/tables/make_tables.sh [path/to/fragfit]
set -euo pipefail
cd "$(dirname "$0")"
F=${1:-../../build/fit/fragfit}
"$F" generate --kind truncated --tau 1.9  --xmin 1e-6 --xmax 1     --n 3000 --seed 101 --out tension_tau1.9.h5
"$F" generate --kind truncated --tau 1.0  --xmin 1e-5 --xmax 0.1   --n 3000 --seed 102 --out shear_brittle_tau1.0.h5
"$F" generate --kind truncated --tau 1.25 --xmin 1e-5 --xmax 0.3   --n 3000 --seed 103 --out shear_plastic_tau1.25.h5
"$F" generate --kind cutoff    --tau 1.5  --xmin 1e-5 --lambda 50  --n 2000 --seed 104 --out cutoff_tau1.5_lambda50.csv
"$F" generate --kind lognormal --mu -7 --sigma 1.5                 --n 2000 --seed 105 --out lognormal_mu-7_sigma1.5.txt
"$F" generate --kind powerlaw  --tau 2.2 --xmin 1 --discrete       --n 2000 --seed 106 --out particle_counts_tau2.2.txt
