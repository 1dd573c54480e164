#!/bin/sh
# fragsim run --checkpoint / --restart: the restarted run's file equals the uninterrupted
# run's (fragsim info, all but file name and wall times), and bad options fail with one
# line naming the option. Usage: checkpoint_cli.sh FRAGSIM TMPDIR
set -u
F=$1
T=$2/checkpoint-cli
rm -rf "$T" && mkdir -p "$T" || exit 1
S="--set sample.target_particles=200 --set integration.max_time=1e-5 --set output.progress=false --set integration.threads=2"
fail() { echo "FAIL: $*"; exit 1; }

"$F" run $S --out "$T/whole.h5" > "$T/whole.txt" || fail "uninterrupted run"
"$F" run $S --out "$T/first.h5" --checkpoint "$T/ck.h5" --checkpoint-every 4e-6 > "$T/first.txt" || fail "checkpointed run"
test -f "$T/ck.h5" || fail "no checkpoint written"
"$F" run --restart "$T/ck.h5" --out "$T/resumed.h5" > "$T/resumed.txt" || fail "restart"
for r in first resumed; do
  grep -v '^run file\|^run time' "$T/whole.txt" > "$T/a.txt"
  grep -v '^run file\|^run time' "$T/$r.txt" > "$T/b.txt"
  cmp -s "$T/a.txt" "$T/b.txt" || { diff "$T/a.txt" "$T/b.txt"; fail "$r differs from the uninterrupted run"; }
done
grep -q 'broken [1-9]' "$T/whole.txt" || fail "nothing broke: the test would not test breaking"

# a run that ends by its stop rule, resumed from a checkpoint inside the impact: it stops at
# the same step (the stop rule's state is in the checkpoint)
Q="--set sample.target_particles=200 --set integration.max_time=1e-4 --set integration.quiet_steps=50 --set integration.quiet_time=1e-6 --set output.progress=false --set integration.threads=2"
"$F" run $Q --out "$T/qwhole.h5" > "$T/qwhole.txt" || fail "uninterrupted quiet run"
grep -q 'stop: quiet' "$T/qwhole.txt" || fail "the quiet run did not stop by its stop rule"
"$F" run $Q --out "$T/qfirst.h5" --checkpoint "$T/qck.h5" --checkpoint-every 3e-5 > /dev/null || fail "checkpointed quiet run"
"$F" run --restart "$T/qck.h5" --out "$T/qresumed.h5" > "$T/qresumed.txt" || fail "quiet restart"
grep -v '^run file\|^run time' "$T/qwhole.txt" > "$T/a.txt"
grep -v '^run file\|^run time' "$T/qresumed.txt" > "$T/b.txt"
cmp -s "$T/a.txt" "$T/b.txt" || { diff "$T/a.txt" "$T/b.txt"; fail "the resumed quiet run differs from the uninterrupted run"; }

# bad input: non-zero exit, one line on stderr naming the problem, no run file
bad() {  # name, expected text, fragsim arguments...
  name=$1; want=$2; shift 2
  if "$F" "$@" --out "$T/bad.h5" > /dev/null 2> "$T/bad.err"; then fail "$name: succeeded"; fi
  test "$(wc -l < "$T/bad.err")" -eq 1 || { cat "$T/bad.err"; fail "$name: not one line on stderr"; }
  grep -qF -- "$want" "$T/bad.err" || { cat "$T/bad.err"; fail "$name: message lacks '$want'"; }
  test ! -e "$T/bad.h5" || fail "$name: wrote a run file"
}
bad "missing checkpoint" "no_such.h5' (checkpoint): file does not exist" run --restart "$T/no_such.h5"
bad "run file as checkpoint" "not a fragsim checkpoint" run --restart "$T/whole.h5"
bad "restart with --set" "fragsim::--restart = $T/ck.h5. Violated constraint: no scene file, --set" run --restart "$T/ck.h5" --set impact.velocity=3
bad "checkpoint without interval" "fragsim::--checkpoint-every = 0" run $S --checkpoint "$T/ck2.h5"
bad "interval without checkpoint" "a checkpoint file when --checkpoint-every is given" run $S --checkpoint-every 1e-6
echo "checkpoint CLI: ok"
