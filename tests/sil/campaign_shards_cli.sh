#!/bin/sh
# `arcpilot campaign` as a user runs it: three shards (one with --jobs 2) merge
# to the unsharded run's summary.json and episodes.jsonl byte for byte; status
# and the refusals of bad flags, files and shard sets say what is wrong.
# Usage: campaign_shards_cli.sh ARCPILOT SOURCE_DIR WORK_DIR
set -eu
cli=$1 src=$2 work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
# expect CODE TEXT CMD...: CMD exits CODE and prints TEXT (stderr or stdout).
expect() {
  code=$1 text=$2
  shift 2
  set +e
  "$@" >"$work/out.txt" 2>"$work/err.txt"
  got=$?
  set -e
  [ "$got" -eq "$code" ] || fail "$* exited $got, want $code: $(cat "$work/err.txt")"
  cat "$work/err.txt" "$work/out.txt" | grep -qF -- "$text" || fail "$*: no '$text' in: $(cat "$work/err.txt" "$work/out.txt")"
}
rm -rf "$work"
mkdir -p "$work"
cat >"$work/c.toml" <<TOML
format = "arcpilot-campaign"
version = 1
name = "cli"
seed = 3
episodes = 12
unit_episodes = 5
blobs = ["$src/firmware/weights/arc-fixed.bin", "$src/firmware/weights/arc-f32.bin"]
scenarios = ["env8", "family:complex:moving:7"]
dynamics = ["kinematic", "ode"]
mode = ["capture", "tracking"]
TOML
"$cli" campaign plan "$work/c.toml" --jobs 2 >"$work/plan.txt"
grep -q "2 blobs x 2 scenarios x 2 dynamics x 2 modes = 16 cells" "$work/plan.txt" || fail "plan: $(cat "$work/plan.txt")"
"$cli" campaign run "$work/c.toml" --out "$work/whole" --quiet
"$cli" campaign run "$work/c.toml" --shard 1/3 --out "$work/s1" --quiet
"$cli" campaign run "$work/c.toml" --shard 2/3 --jobs 2 --out "$work/s2" --quiet
expect 1 "shards missing: 3 of 3" "$cli" campaign merge "$work/s1" "$work/s2" --out "$work/m"
expect 1 "shard 3/3       missing" "$cli" campaign status "$work/s2" "$work/s1"
"$cli" campaign run "$work/c.toml" --shard 3/3 --out "$work/s3" --quiet
"$cli" campaign status "$work/s3" "$work/s1" "$work/s2" >"$work/status.txt" || fail "status of a complete set exited non-zero"
grep -q "campaign cli: complete" "$work/status.txt" || fail "status: $(cat "$work/status.txt")"
expect 1 "given twice" "$cli" campaign merge "$work/s1" "$work/s2" "$work/s3" "$work/s2" --out "$work/m"
"$cli" campaign merge "$work/s3" "$work/s1" "$work/s2" --out "$work/m" >/dev/null
cmp "$work/m/summary.json" "$work/whole/summary.json" || fail "merged summary.json differs from the unsharded run's"
cmp "$work/m/episodes.jsonl" "$work/whole/episodes.jsonl" || fail "merged episodes.jsonl differs"
[ -s "$work/m/summary.png" ] || fail "merge drew no summary.png"
[ "$(wc -l <"$work/m/episodes.jsonl")" -eq 192 ] || fail "episodes.jsonl does not hold 16 x 12 episodes"

# Another campaign file's shard is refused, by run and by merge.
sed 's/seed = 3/seed = 4/' "$work/c.toml" >"$work/other.toml"
"$cli" campaign run "$work/other.toml" --shard 2/3 --out "$work/o2" --quiet
expect 1 "a shard of another campaign file" "$cli" campaign merge "$work/s1" "$work/o2" "$work/s3" --out "$work/m2"
expect 1 "holds a shard of another campaign file" "$cli" campaign run "$work/other.toml" --shard 2/3 --out "$work/s2"
# Flags and files.
expect 2 "--shard: k must be in 1..3, got '4/3'" "$cli" campaign run "$work/c.toml" --shard 4/3 --out "$work/x"
expect 2 "--shard: expected k/N" "$cli" campaign run "$work/c.toml" --shard two --out "$work/x"
expect 105 "--jobs" "$cli" campaign run "$work/c.toml" --jobs 0 --out "$work/x"
expect 2 "cannot open campaign file" "$cli" campaign plan "$work/none.toml"
printf 'format = "arcpilot-campaign"\nversion = 1\nname = "x"\nseed = 1\nepisodes = 2\nblobs = "'"$src/firmware/weights/arc-fixed.bin"'"\nscenarios = "env1"\ndynamics = "ode"\nshield = ["off", "auto"]\n' >"$work/bad.toml"
expect 2 "bad.toml:9: shield must be on or off, not \"auto\"" "$cli" campaign plan "$work/bad.toml"
expect 2 "--slurm is required" "$cli" campaign submit "$work/c.toml" --out "$work/x"
expect 2 "the Slurm scripts need a path without spaces" "$cli" campaign submit "$work/c.toml" --slurm --out "$work/x y"
# --dry-run writes the job array's script (no Slurm needed): task k runs shard k/N.
"$cli" campaign submit "$work/c.toml" --slurm --array 5 --jobs 2 --dry-run --out "$work/sub" >/dev/null
grep -qF -- "--shard \"\$k/5\" --jobs \"\${SLURM_CPUS_PER_TASK:-2}\" --out \"$work/sub/shard-\$k\"" "$work/sub/slurm/shards.sbatch" ||
  fail "shards.sbatch: $(cat "$work/sub/slurm/shards.sbatch")"
grep -qF "campaign merge $work/sub/shard-1 $work/sub/shard-2 $work/sub/shard-3 $work/sub/shard-4 $work/sub/shard-5 --out" \
  "$work/sub/slurm/merge.sbatch" || fail "merge.sbatch: $(cat "$work/sub/slurm/merge.sbatch")"
[ ! -e "$work/x" ] || fail "a refused command created $work/x"
echo "1 passed, 0 failed"
