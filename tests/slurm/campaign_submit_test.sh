#!/usr/bin/env bash
# ctest label slurm: a campaign through `arcpilot campaign submit --slurm` on a
# throw-away single-node cluster (cluster.sh) merges to the same summary.json,
# byte for byte, as `arcpilot campaign run` without shards; and with one array
# task cancelled the merge does not happen, `campaign status` names the missing
# shard, and submitting again runs only that shard and completes the campaign.
# Usage: campaign_submit_test.sh ARCPILOT SOURCE_DIR WORK_DIR
set -euo pipefail
arcpilot=$1 src=$2 work=$(realpath -m "$3")
source "$src/tests/slurm/cluster.sh"

fail() { echo "FAIL: $*" >&2; exit 1; }

rm -rf "$work"
mkdir -p "$work"
trap cluster_stop EXIT
cluster_start "$work/cluster"

# 6 cells x 3 units of 4 episodes: every shard of 4 gets units of several cells.
cat >"$work/campaign.toml" <<TOML
format = "arcpilot-campaign"
version = 1
name = "slurm-test"
seed = 11
episodes = 12
unit_episodes = 4
blobs = ["$src/firmware/weights/arc-fixed.bin"]
scenarios = ["env7", "family:sparse:0..1"]
dynamics = ["kinematic", "ode"]
TOML

"$arcpilot" campaign run "$work/campaign.toml" --out "$work/unsharded" --quiet

# Waits until this cluster has no job left (bounded, so a stuck job fails the test).
wait_idle() {
  for _ in $(seq 1 600); do
    [ -z "$(squeue -h -o %i)" ] && return 0
    sleep 0.2
  done
  squeue >&2
  fail "jobs still queued after 120 s (logs: $work/*/slurm/)"
}
job_state() { scontrol show job "$1" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u | tr '\n' ' ' | sed 's/ $//'; }
ids() { sed -n 's/^array job \([0-9]*\) .*merge job \([0-9]*\) .*/\1 \2/p' <<<"$1"; }

echo "== a 4-task array and its merge job"
out=$("$arcpilot" campaign submit "$work/campaign.toml" --slurm --array 4 --out "$work/a")
echo "$out"
read -r array merge <<<"$(ids "$out")"
[ -n "${merge:-}" ] || fail "submit printed no job ids: $out"
wait_idle
[ "$(job_state "$array")" = COMPLETED ] || fail "array job $array: $(job_state "$array")"
[ "$(job_state "$merge")" = COMPLETED ] || fail "merge job $merge: $(job_state "$merge") (log: $work/a/slurm/merge.log)"
cmp "$work/a/merged/summary.json" "$work/unsharded/summary.json" || fail "merged summary.json differs from the unsharded run's"
cmp "$work/a/merged/episodes.jsonl" "$work/unsharded/episodes.jsonl" || fail "merged episodes.jsonl differs"
echo "merged summary.json is byte-identical to the unsharded run's"

echo "== one array task cancelled, then submitted again"
out=$("$arcpilot" campaign submit "$work/campaign.toml" --slurm --array 4 --hold --out "$work/b")
echo "$out"
read -r array merge <<<"$(ids "$out")"
[ -n "${merge:-}" ] || fail "submit printed no job ids: $out"
scancel "${array}_3"
scontrol release "$array"
wait_idle
[ ! -e "$work/b/merged/summary.json" ] || fail "a merge ran although shard 3 was cancelled"
[ ! -e "$work/b/shard-3" ] || fail "the cancelled task 3 wrote $work/b/shard-3"
echo "merge job $merge: $(job_state "$merge")"
set +e
status=$("$arcpilot" campaign status "$work"/b/shard-*)
code=$?
set -e
echo "$status"
[ "$code" -eq 1 ] || fail "campaign status exited $code for an incomplete campaign (want 1)"
grep -q '^shard 3/4 *missing' <<<"$status" || fail "campaign status does not name shard 3/4 as missing"

out=$("$arcpilot" campaign submit "$work/campaign.toml" --slurm --array 4 --out "$work/b")
echo "$out"
grep -q '(shards 3 of 4)' <<<"$out" || fail "the second submit did not submit exactly shard 3: $out"
read -r array merge <<<"$(ids "$out")"
wait_idle
[ "$(job_state "$merge")" = COMPLETED ] || fail "merge job $merge: $(job_state "$merge") (log: $work/b/slurm/merge.log)"
"$arcpilot" campaign status "$work"/b/shard-* >/dev/null || fail "campaign status: not complete after the resubmission"
cmp "$work/b/merged/summary.json" "$work/unsharded/summary.json" || fail "merged summary.json differs after the resubmission"
echo "resubmitting the missing shard completed the campaign; summary.json byte-identical"
echo "1 passed, 0 failed"
