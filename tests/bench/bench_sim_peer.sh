#!/bin/sh
# Like-for-like peer run: fragsim's engine (bench_sim_peer) and YADE on the same
# packing (tests/bench/peers sphere24k: 24 186 spheres), the same touching-pair bond
# list (55 558 bonds), dt = 5e-8 s, the same number of steps, breaking off in both, run
# in turn in one sitting; then fragsim alone with the Delaunay bonds (about 3x the beams).
# Usage: bench_sim_peer.sh BENCH_SIM_PEER PEERS_DIR [steps] [out_dir]
#   BENCH_SIM_PEER: the built tests/bench/bench_sim_peer; PEERS_DIR: tests/bench/peers
set -eu
bin=$1
peers=$(cd "$2" && pwd)  # absolute: YADE runs in $out
steps=${3:-1000}
out=${4:-/tmp/bench_sim_peer}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
export OMP_WAIT_POLICY=passive
xyzr=$peers/sphere24k.xyzr
bonds=$peers/sphere24k.bonds
for t in 1 2; do
  echo "== fragsim touching bonds, breaking off, $t thread(s)"
  "$bin" "$xyzr" "$bonds" "$steps" "$t" | tee "$out/fragsim_touching_$t.txt"
  echo "== yade touching bonds, breaking off (COH=1e30), -j$t"
  (cd "$out" && COH=1e30 GEOM=file GEOBASE="$peers/sphere24k" NSTEPS="$steps" OMP_NUM_THREADS=$t \
     yade -n -x -j$t "$here/bench_sim_peer_yade.py" 2>&1 | grep -E "SETUP|RESULT" | tee "yade_touching_$t.txt")
done
for t in 1 2; do
  echo "== fragsim Delaunay bonds, breaking off, $t thread(s)"
  "$bin" "$xyzr" delaunay "$steps" "$t" | tee "$out/fragsim_delaunay_$t.txt"
done
