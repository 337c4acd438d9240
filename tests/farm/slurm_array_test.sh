#!/usr/bin/env bash
# A real scheduler renders a shot (issue: animated shots and the farm; docs/farm.md): a single-node
# Slurm on 127.0.0.1 (munged, slurmctld, slurmd, all in a temporary folder with their own socket,
# ports, state and spool), a 12-frame shot submitted as a 4-task job array through
# tools/farm/lightshafts-array.sh, and every frame checked against one sequential run, bit for bit.
# Exit 77 (skipped, with the reason) where Slurm cannot start: not root, packages missing, a daemon
# that does not come up. Every daemon is stopped by its pid file on exit; everything is bounded in time.
#
#   slurm_array_test.sh BIN_DIR SOURCE_DIR
set -euo pipefail
bin=$1 src=$2
skip() { echo "SKIPPED: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "a single-node Slurm needs root here (SlurmdUser=root, no cgroups)"
for cmd in munged slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$cmd" >/dev/null || skip "$cmd not found (Debian packages slurm-wlm and munge)"
done

T=$(mktemp -d /tmp/lightshafts-slurm.XXXXXX)
chmod 711 "$T"
stop() {
  for d in slurmd slurmctld munged; do
    [ -f "$T/$d.pid" ] && kill "$(cat "$T/$d.pid")" 2>/dev/null || true
  done
  for _ in $(seq 50); do
    alive=0
    for d in slurmd slurmctld munged; do [ -f "$T/$d.pid" ] && kill -0 "$(cat "$T/$d.pid")" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break
    sleep 0.1
  done
  for d in slurmd slurmctld munged; do [ -f "$T/$d.pid" ] && kill -9 "$(cat "$T/$d.pid")" 2>/dev/null || true; done
  rm -rf "$T"
}
trap stop EXIT
logs() { for f in "$T"/*.log; do echo "--- $f"; tail -n 15 "$f"; done; }

# Free ports (a connection to a free one is refused).
free_port() {
  local p
  while :; do
    p=$((20000 + RANDOM % 30000))
    (exec 3<>/dev/tcp/127.0.0.1/$p) 2>/dev/null || { echo $p; return; }
  done
}
ctld_port=$(free_port)
slurmd_port=$(free_port)
[ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$((ctld_port + 1))

# The daemons never see the test's sanitizer preload.
daemon() { env -u LD_PRELOAD -u ASAN_OPTIONS -u LSAN_OPTIONS -u UBSAN_OPTIONS "$@"; }

dd if=/dev/urandom of="$T/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge.key"
daemon munged -f --socket="$T/munge.sock" --key-file="$T/munge.key" --pid-file="$T/munged.pid" \
  --log-file="$T/munged.log" --seed-file="$T/munged.seed" || { logs; skip "munged did not start"; }

mkdir -p "$T/state" "$T/spool"
cat > "$T/slurm.conf" <<CONF
ClusterName=lightshafts
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$T/munge.sock
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$T/slurm.conf
daemon slurmctld -c -f "$SLURM_CONF" || { logs; skip "slurmctld did not start"; }
daemon slurmd -f "$SLURM_CONF" -N localhost || { logs; skip "slurmd did not start"; }
up=0
for _ in $(seq 60); do
  if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then up=1; break; fi
  sleep 0.5
done
[ $up = 1 ] || { logs; skip "the Slurm node did not become idle within 30 s"; }
echo "Slurm up: slurmctld on 127.0.0.1:$ctld_port, slurmd on :$slurmd_port"

# The shot: 12 frames of a small moving-camera scene.
cat > "$T/shot.json" <<'SCENE'
{"camera": {"width": 64, "height": 48, "keyframes": [
   {"time": 0.0, "position": [0, 0, -8], "look_at": [10, 0, -3]},
   {"time": 0.5, "position": [1, 0.5, -7], "look_at": [10, 1.5, -2.5], "fov_y_deg": 55}]},
 "surface": {"resolution": 24}}
SCENE
frames=0-11 fps=24 tasks=4
job=$(sbatch --parsable --array=0-$((tasks - 1)) -D "$T" -o "$T/task_%a.out" \
        --export=ALL,LIGHTSHAFTS_RENDER="$bin/lightshafts-render" \
        "$src/tools/farm/lightshafts-array.sh" "$T/shot.json" "$T/farm" "$frames" "$fps")
job=${job%%;*}
echo "submitted job array $job ($tasks tasks, frames $frames)"
done_=0
for _ in $(seq 480); do
  [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && { done_=1; break; }
  sleep 0.5
done
[ $done_ = 1 ] || { logs; squeue; echo "FAILED: the job array did not finish within 240 s"; exit 1; }
cat "$T"/task_*.out
codes=$(scontrol -o show job "$job" | grep -o 'ExitCode=[0-9:]*' | sort | uniq -c)
echo "exit codes: $codes"
[ "$(scontrol -o show job "$job" | grep -c 'ExitCode=0:0')" = $tasks ] || { logs; echo "FAILED: not every task exited 0"; exit 1; }

# The same shot in one sequential run, and every frame compared bit for bit.
mkdir -p "$T/seq"
"$bin/lightshafts-render" --scene "$T/shot.json" --frames "$frames" --fps "$fps" --out "$T/seq/frame_####.exr" -q
n=0
for f in $(seq 0 11); do
  name=$(printf 'frame_%04d.exr' "$f")
  [ -f "$T/farm/$name" ] || { echo "FAILED: $name missing from the farm's output"; exit 1; }
  "$bin/lightshafts-compare" "$T/farm/$name" "$T/seq/$name" --json | grep -q '"identical": true' \
    || { echo "FAILED: $name differs from the sequential render"; "$bin/lightshafts-compare" "$T/farm/$name" "$T/seq/$name"; exit 1; }
  n=$((n + 1))
done
[ "$(ls "$T/farm" | wc -l)" = 12 ] || { ls -la "$T/farm"; echo "FAILED: expected exactly 12 files"; exit 1; }
echo "PASSED: $n frames from $tasks Slurm array tasks equal the sequential render bit for bit"
