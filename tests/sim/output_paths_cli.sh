#!/bin/sh
# fragsim refuses a bad output path before the work: an existing folder where a file is asked
# for, a path under a regular file, a folder no file can be created in (/sys, which root cannot
# write either). Each refusal is one line on stderr naming the subcommand, the option and the
# path, exit status 1, no progress or status line (nothing was packed, run or read) and no
# file left behind. Usage: output_paths_cli.sh FRAGSIM TMPDIR sim|studies
set -u
F=$1
T=$2/output-paths-cli-$3
rm -rf "$T" && mkdir -p "$T/folder" || exit 1
echo x > "$T/file.txt"
echo x > "$T/s.h5.parts"  # where sweep -o s.h5 puts its part files by default
# small enough that a regression (the work done after all) ends quickly and shows its lines
S="--set sample.target_particles=200 --set integration.max_time=1e-5 --set integration.threads=1"
fail() { echo "FAIL: $*"; exit 1; }

refused() {  # name, expected text, fragsim arguments...
  name=$1; want=$2; shift 2
  "$F" "$@" > "$T/out.txt" 2> "$T/err.txt"
  status=$?
  test $status -eq "${STATUS:-1}" || { cat "$T/err.txt"; fail "$name: exit status $status, expected ${STATUS:-1}"; }
  test "$(wc -l < "$T/err.txt")" -eq 1 || { cat "$T/err.txt"; fail "$name: not one line on stderr"; }
  grep -qF -- "$want" "$T/err.txt" || { cat "$T/err.txt"; fail "$name: message lacks '$want'"; }
  ! grep -q '^\[pack\]\|^\[sweep\]\|^\[precision\]\|^step \|^wrote ' "$T/out.txt" "$T/err.txt" ||
    fail "$name: the work started"
  msg=$(cat "$T/err.txt")
  rm -f "$T/out.txt" "$T/err.txt"
  left=$(ls -A "$T" | tr '\n' ' ')
  test "$left" = "file.txt folder s.h5.parts " || fail "$name: left '$left' behind"
  test -z "$(ls -A "$T/folder")" || fail "$name: wrote into the folder"
  echo "ok: $name: $msg"
}

if [ "$3" = sim ]; then
  refused "run --out folder" "fragsim run --out: cannot write '$T/folder': it is a folder, expected a file name" \
    run $S --out "$T/folder"
  refused "run --out under a file" "fragsim run --out: cannot write '$T/file.txt/runs/run.h5': the folder '$T/file.txt/runs' cannot be created: '$T/file.txt' is not a folder" \
    run $S --out "$T/file.txt/runs/run.h5"
  refused "run --out in /sys" "fragsim run --out: cannot write '/sys/run.h5': no file can be created in the folder '/sys'" \
    run $S --out /sys/run.h5
  refused "run --checkpoint folder" "fragsim run --checkpoint: cannot write '$T/folder': it is a folder" \
    run $S --out "$T/run.h5" --checkpoint "$T/folder" --checkpoint-every 1e-6
  refused "run --xdmf in /sys" "fragsim run --xdmf: cannot write '/sys/final.xdmf': no file can be created in the folder '/sys'" \
    run $S --out "$T/run.h5" --xdmf /sys/final.xdmf
  refused "run --restart, --out folder (before the checkpoint is read)" "fragsim run --out: cannot write '$T/folder': it is a folder" \
    run --restart "$T/no_such_ck.h5" --out "$T/folder"
  refused "pack --out folder" "fragsim pack --out: cannot write '$T/folder': it is a folder" \
    pack $S --out "$T/folder"
  refused "info --morphology-csv in /sys (before the run file is read)" "fragsim info --morphology-csv: cannot write '/sys/m.csv'" \
    info "$T/no_such_run.h5" --morphology-csv /sys/m.csv
  refused "picture --out folder (before the run file is read)" "fragsim picture --out: cannot write '$T/folder': it is a folder" \
    picture "$T/no_such_run.h5" --out "$T/folder"
  # a sample larger than the memory (about 1 kB per sphere of the packing box, 209 GB) is
  # refused by the packer before it allocates: a scene value out of this machine's range (2)
  if [ "$(awk '/MemAvailable/ {print $2}' /proc/meminfo)" -lt 190000000 ]; then
    for c in pack run sweep; do
      v=; [ $c = sweep ] && v="-v 40"
      STATUS=2 refused "$c of 1e8 particles" "sample.target_particles = 100000000. Violated constraint: a sample this machine can hold: packing it needs about" \
        $c --set sample.target_particles=100000000 $v --out "$T/big.h5"
    done
  fi
  refused "picture beside a run file in /sys" "fragsim picture --out (default: the run file's name with .png): cannot write '/sys/run.png'" \
    picture /sys/run.h5
else
  V="-v 50 -k 1"
  refused "sweep --out folder" "fragsim sweep --out: cannot write '$T/folder': it is a folder" \
    sweep $V $S --out "$T/folder"
  refused "sweep --out in /sys" "fragsim sweep --out: cannot write '/sys/sweep.h5': no file can be created in the folder '/sys'" \
    sweep $V $S -o /sys/sweep.h5
  refused "sweep default parts folder a file" "fragsim sweep --parts (default: OUT.parts): cannot write '$T/s.h5.parts': it exists and is not a folder" \
    sweep $V $S -o "$T/s.h5"
  refused "sweep --parts under a file" "fragsim sweep --parts: cannot write '$T/file.txt/parts': the folder '$T/file.txt/parts' cannot be created: '$T/file.txt' is not a folder" \
    sweep $V $S -o "$T/sweep.h5" --parts "$T/file.txt/parts"
  refused "sweep --final-states a file" "fragsim sweep --final-states: cannot write '$T/file.txt': it exists and is not a folder" \
    sweep $V $S -o "$T/sweep.h5" --final-states "$T/file.txt"
  refused "analyze --out a file (before the sweep file is read)" "fragsim analyze --out: cannot write '$T/file.txt': it exists and is not a folder" \
    analyze "$T/no_such_sweep.h5" --out "$T/file.txt"
  refused "calibrate --out in /sys" "fragsim calibrate --out: cannot write '/sys/calibration': the folder '/sys/calibration' cannot be created in '/sys'" \
    calibrate $S --out /sys/calibration
  refused "calibrate --target-youngs, --out a file" "fragsim calibrate --out: cannot write '$T/file.txt': it exists and is not a folder" \
    calibrate --target-youngs 1.3e9 --target-poisson 0.21 --out "$T/file.txt"
  refused "precision --out under a file" "fragsim precision --out: cannot write '$T/file.txt/p'" \
    precision $S --safety 0.2,0.4 --integrators velocity_verlet --particles none --realizations 0 --out "$T/file.txt/p"
  refused "scan --out in /sys (before the run file is read)" "fragsim scan --out: cannot write '/sys/pages'" \
    scan "$T/no_such_run.h5" --dpi 600 --out /sys/pages
  refused "scan-check --out a file" "fragsim scan-check --out: cannot write '$T/file.txt': it exists and is not a folder" \
    scan-check "$T/folder" --out "$T/file.txt"
fi
echo "output paths CLI ($3): ok"
