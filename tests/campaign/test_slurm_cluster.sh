#!/usr/bin/env bash
# The Slurm array job of flatquad-campaign on a real one-node cluster (CTest: campaign_slurm_cluster,
# label `cluster`):
#   1. installs Debian's slurmd, slurmctld and munge when missing (apt-get, needs root; no service
#      is started by the installation: a policy-rc.d denies it for the duration);
#   2. writes a munge key and a slurm.conf for one node on localhost into a temporary directory
#      (free ports, proctrack/linuxproc, task/none, no cgroups, no accounting) and starts munged,
#      slurmctld and slurmd from it;
#   3. submits scripts/slurm/campaign.sbatch as a 4-task array and campaign-merge.sbatch as a job
#      depending on it, waits for both (with a timeout), and checks that they completed;
#   4. checks that the merged directory equals a local run of the same campaign: runs.csv without
#      its *_seconds columns and summary.json without its *_seconds keys byte for byte, and
#      campaign.yaml and state.json byte for byte;
#   5. always stops what it started (scontrol shutdown, then the daemons by the pids they wrote)
#      and removes the temporary directory.
#
# Usage: test_slurm_cluster.sh FLATQUAD_CAMPAIGN_EXE SOURCE_DIR WORK_DIR
set -euo pipefail
exe=$(readlink -f "$1")
src=$(readlink -f "$2")
work=$3
timeout_s=${FLATQUAD_SLURM_TIMEOUT:-120}
python=/usr/bin/python3
[[ -x $python ]] || python=python3

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

mkdir -p "$work"
work=$(readlink -f "$work")

# ---- 1. packages ---------------------------------------------------------------------------
missing=()
for p in slurmd slurmctld slurm-client munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  [[ $(id -u) -eq 0 ]] || fail "installing ${missing[*]} needs root (apt-get); run as root or install them"
  echo "installing ${missing[*]} (log: $work/apt.log)"
  policy=/usr/sbin/policy-rc.d
  made_policy=0
  if [[ ! -e $policy ]]; then
    printf '#!/bin/sh\nexit 101\n' >"$policy" && chmod +x "$policy" && made_policy=1
  fi
  export DEBIAN_FRONTEND=noninteractive
  ok=0
  apt-get install -y -q --no-install-recommends "${missing[@]}" >"$work/apt.log" 2>&1 && ok=1
  if ((!ok)); then
    apt-get update -q >>"$work/apt.log" 2>&1 &&
      apt-get install -y -q --no-install-recommends "${missing[@]}" >>"$work/apt.log" 2>&1 && ok=1
  fi
  ((made_policy)) && rm -f "$policy"
  ((ok)) || { tail -20 "$work/apt.log" >&2; fail "apt-get install ${missing[*]} failed"; }
fi
for t in munged slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$t" >/dev/null || fail "$t not found after installing slurmd, slurmctld and munge"
done

# ---- 2. the cluster ------------------------------------------------------------------------
# Short paths: the munge socket's path must fit a sockaddr_un (108 bytes).
tmp=$(mktemp -d /tmp/flatquad-slurm.XXXXXX)
chmod 755 "$tmp"
started=0
cleanup() {
  local status=$?
  if ((started)); then
    SLURM_CONF=$tmp/slurm.conf scontrol shutdown >/dev/null 2>&1 || true
    for i in $(seq 50); do
      alive=0
      for f in "$tmp/slurmctld.pid" "$tmp/slurmd.pid"; do
        [[ -s $f ]] && kill -0 "$(cat "$f")" 2>/dev/null && alive=1
      done
      ((alive)) || break
      sleep 0.1
    done
    for f in "$tmp/slurmctld.pid" "$tmp/slurmd.pid"; do
      [[ -s $f ]] && kill -9 "$(cat "$f")" 2>/dev/null || true
    done
  fi
  if [[ -s $tmp/munge/munged.pid ]]; then
    # munged removes its socket and pid file as it exits: wait for it before removing $tmp
    local munged_pid
    munged_pid=$(cat "$tmp/munge/munged.pid")
    kill "$munged_pid" 2>/dev/null || true
    for i in $(seq 50); do
      kill -0 "$munged_pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -9 "$munged_pid" 2>/dev/null || true
  fi
  if ((status != 0)); then
    for f in "$tmp"/slurmctld.log "$tmp"/slurmd.log "$tmp"/*.out "$tmp"/munge/munged.log; do
      [[ -f $f ]] && { echo "---- $f" >&2; tail -15 "$f" >&2; }
    done
  fi
  # the test's verdict is $status; a directory that is still being emptied is retried, not fatal
  rm -rf "$tmp" 2>/dev/null || { sleep 0.5; rm -rf "$tmp" || true; }
  exit $status
}
trap cleanup EXIT
trap 'exit 130' INT TERM

mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool"
chmod 755 "$tmp/munge"  # munged wants its socket directory searchable by all
head -c 1024 /dev/urandom >"$tmp/munge/munge.key"
chmod 400 "$tmp/munge/munge.key"
munged --socket="$tmp/munge/munge.sock" --key-file="$tmp/munge/munge.key" \
  --log-file="$tmp/munge/munged.log" --pid-file="$tmp/munge/munged.pid" \
  --seed-file="$tmp/munge/munged.seed" || fail "munged did not start"
munge -S "$tmp/munge/munge.sock" -n | unmunge -S "$tmp/munge/munge.sock" >/dev/null ||
  fail "munge cannot encode and decode a credential"

free_port() {
  "$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
ctld_port=$(free_port)
slurmd_port=$(free_port)
[[ $ctld_port != "$slurmd_port" ]] || slurmd_port=$((ctld_port + 1))
node=$(hostname -s)
cpus=$(nproc)
cat >"$tmp/slurm.conf" <<EOF
ClusterName=flatquadtest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MinJobAge=600
KillWait=5
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$tmp/slurm.conf
started=1
slurmctld -f "$SLURM_CONF" -c -i || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
state=""
for i in $(seq 100); do
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null || true)
  [[ $state == idle* ]] && break
  sleep 0.2
done
[[ $state == idle* ]] || fail "the node did not become idle (state '$state')"

# ---- 3. the campaign: locally, then as the array job and its merge -------------------------
cat >"$tmp/c.yaml" <<EOF
name: slurm-test
base: $src/tests/campaign/short-track.yaml
mode: track
runs: 40
seed: 17
set: {track.plant.disturbances.x: "A*cos(w*t + p)"}
parameters:
  A: {uniform: [0, 0.4]}
  w: {uniform: [1, 3]}
  p: {uniform: [0, 6.283185307179586]}
sample:
  vehicle.mass: {normal: {mean: 0.5, std: 0.04}, truncate: [0.42, 0.6]}
  track.plant.arm_length_error: {uniform: [0, 0.3]}
EOF
"$exe" "$tmp/c.yaml" -o "$tmp/local" --jobs 2 --no-plots -q || fail "the local run failed"

cd "$tmp"
array=$(sbatch --parsable --array=0-3 --chdir="$tmp" --output="$tmp/shard-%a.out" \
  --export=ALL,FLATQUAD_CAMPAIGN="$exe" "$src/scripts/slurm/campaign.sbatch" "$tmp/c.yaml" "$tmp/out") ||
  fail "sbatch of the array job failed"
merge=$(sbatch --parsable --dependency=afterok:"$array" --chdir="$tmp" --output="$tmp/merge.out" \
  --export=ALL,FLATQUAD_CAMPAIGN="$exe" "$src/scripts/slurm/campaign-merge.sbatch" "$tmp/out" --no-plots) ||
  fail "sbatch of the merge job failed"
echo "submitted array job $array and merge job $merge"
deadline=$((SECONDS + timeout_s))
while [[ -n $(squeue -h -j "$array,$merge" 2>/dev/null) ]]; do
  ((SECONDS < deadline)) || { squeue >&2; fail "the jobs did not finish within $timeout_s s"; }
  sleep 0.5
done
for k in 0 1 2 3; do
  job=$(scontrol show job "${array}_$k" 2>/dev/null || true)
  [[ $job == *"JobState=COMPLETED"* && $job == *"ExitCode=0:0"* ]] ||
    fail "array task $k did not complete: $(grep -o 'JobState=[A-Z_]*.*ExitCode=[0-9:]*' <<<"$job" | head -1)"
  [[ -f $tmp/out/shard-$k/state.json ]] || fail "array task $k wrote no shard directory"
  grep -q "\"shard\": \"$k/4\"" "$tmp/out/shard-$k/state.json" || fail "shard-$k is not shard $k/4"
done
job=$(scontrol show job "$merge")
[[ $job == *"JobState=COMPLETED"* && $job == *"ExitCode=0:0"* ]] ||
  fail "the merge job did not complete: $(grep -o 'JobState=[A-Z_]*' <<<"$job")"

# ---- 4. the merged directory equals the local run ----------------------------------------------
"$python" - "$tmp/local" "$tmp/out/merged" <<'EOF' || fail "the merged result differs from the local run"
import csv, io, json, sys
local, merged = sys.argv[1], sys.argv[2]

def csv_text(d):
    rows = list(csv.reader(open(f"{d}/runs.csv", newline="")))
    keep = [i for i, h in enumerate(rows[0]) if not h.endswith("_seconds")]
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    for r in rows:
        w.writerow([r[i] for i in keep])
    return out.getvalue()

def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if not k.endswith("_seconds")}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o

ok = True
a, b = csv_text(local), csv_text(merged)
if a != b or a.count("\n") != 41:
    print(f"runs.csv differs ({a.count(chr(10))} and {b.count(chr(10))} lines)", file=sys.stderr)
    ok = False
sa = json.dumps(strip(json.load(open(f"{local}/summary.json"))), sort_keys=False)
sb = json.dumps(strip(json.load(open(f"{merged}/summary.json"))), sort_keys=False)
if sa != sb:
    print("summary.json differs", file=sys.stderr)
    ok = False
for f in ("campaign.yaml", "state.json"):
    if open(f"{local}/{f}", "rb").read() != open(f"{merged}/{f}", "rb").read():
        print(f"{f} differs", file=sys.stderr)
        ok = False
sys.exit(0 if ok else 1)
EOF
echo "slurm: 4 shards and the merge on a one-node cluster equal the local run"
