#!/bin/sh
# arcpilot sil on real SocketCAN vcan0 with arcpilot-fw as its own process,
# can-utils' candump recording the bus; the results must equal the loopback run
# with the same seed. Runs in the QEMU VM where the host kernel has no CAN; both
# runs happen there, so the comparison is of the bus alone, not of the host CPU
# against QEMU's (whose TCG mis-executes some AVX2 gathers: docs/VCAN.md).
# usage: sil_vcan.sh PYTHON RUNNER ARCPILOT ARCPILOT_FW SCENARIO_DIR WORKDIR
set -eu
python=$1 runner=$2 arcpilot=$3 fw=$4 scenarios=$5 work=$6
episodes=20 seed=17
rm -rf "$work" && mkdir -p "$work/vcan"
"$arcpilot" blob new --random --seed 23 --type fixed --out "$work/blob.bin" >/dev/null
cat > "$work/vcan/run.sh" <<SH
#!/bin/sh
set -eu
ARCPILOT_SCENARIO_DIR="$scenarios" "$arcpilot" sil --blob "$work/blob.bin" --scenario env7 \
  --episodes $episodes --seed $seed --bus loopback --out "$work/vcan/loopback" --no-plots --quiet
# candump writes to the VM's RAM: the 9p share is too slow to keep up with the bus.
candump -L vcan0 > /tmp/candump.log &
dump=\$!
sleep 0.5
ARCPILOT_SCENARIO_DIR="$scenarios" "$arcpilot" sil --blob "$work/blob.bin" --scenario env7 \
  --episodes $episodes --seed $seed --bus socketcan:vcan0 --fw "$fw" --out "$work/vcan/run" --no-plots --quiet
sleep 0.5
kill \$dump
wait \$dump || true
cp /tmp/candump.log "$work/vcan/candump.log"
SH
chmod +x "$work/vcan/run.sh"
status=0
"$python" "$runner" --timeout 280 --skip-if-no-qemu --add "$arcpilot" --add "$fw" --add "$work/blob.bin" \
  --add "$scenarios" --libs-for /usr/bin/candump --out "$work/vcan" -- "$work/vcan/run.sh" || status=$?
[ $status -eq 77 ] && exit 77
[ $status -eq 0 ] || { echo "sil_vcan: the VM run failed ($status)"; exit 1; }
cmp "$work/vcan/loopback/episodes.jsonl" "$work/vcan/run/episodes.jsonl" ||
  { echo "sil_vcan: vcan episodes differ from loopback"; diff "$work/vcan/loopback/episodes.jsonl" "$work/vcan/run/episodes.jsonl" | head; exit 1; }
n=$(wc -l < "$work/vcan/run/episodes.jsonl")
[ "$n" -eq $episodes ] || { echo "sil_vcan: $n episodes, expected $episodes"; exit 1; }
# candump saw every frame the SIL logged (the SIL's own log and candump's agree on count).
sil_frames=$(wc -l < "$work/vcan/run/bus.log")
dump_frames=$(grep -c ' vcan0 ' "$work/vcan/candump.log" || true)
[ "$dump_frames" -ge "$sil_frames" ] && [ "$sil_frames" -gt 1000 ] ||
  { echo "sil_vcan: candump recorded $dump_frames frames, the SIL logged $sil_frames"; exit 1; }
log2asc -I "$work/vcan/candump.log" vcan0 > "$work/vcan/candump.asc"
asc=$(grep -c ' Rx ' "$work/vcan/candump.asc" || true)
[ "$asc" -eq "$dump_frames" ] || { echo "sil_vcan: log2asc wrote $asc frames of $dump_frames"; exit 1; }
echo "sil_vcan: $episodes episodes equal to loopback; candump $dump_frames frames; log2asc ok"
