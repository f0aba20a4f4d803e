#!/bin/bash
# garmentgen batch --slurm against a real single-node Slurm started here: a munge key and munged,
# a generated slurm.conf (the node is localhost), slurmctld and slurmd, then a small manifest
# submitted as a job array, waited for, collected, and the merged summary checked; with --no-wait
# and --collect as a second pass. Everything is shut down on exit, also on failure.
#
# usage: slurm_test.sh GARMENTGEN
# Exit 0: passed; 77: skipped (Slurm or munge not installed: `make deps` installs them); else failed.
set -u
GG=${1:?usage: slurm_test.sh GARMENTGEN}
GG=$(readlink -f "$GG")

for tool in munged slurmctld slurmd sbatch squeue scontrol sinfo; do
  if ! command -v "$tool" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$tool" ]; then
    echo "SKIP: $tool not found; install the Debian packages slurm-wlm and munge (make deps does)"
    exit 77
  fi
done
export PATH="$PATH:/usr/sbin"

WORK=$(mktemp -d /tmp/gg_slurm_test.XXXXXX)
chmod 755 "$WORK"
PIDS=()
fail() {
  echo "FAIL: $*"
  for f in "$WORK"/log/*.log "$WORK"/out/slurm/logs/*.out "$WORK"/out/logs/*.log; do
    [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }
  done
  exit 1
}
cleanup() {
  [ -n "${SLURM_CONF:-}" ] && scancel --quiet -u "$(id -un)" >/dev/null 2>&1
  for f in "$WORK"/run/slurmd.pid "$WORK"/run/slurmctld.pid "$WORK"/run/munged.pid; do
    [ -f "$f" ] && kill "$(cat "$f")" 2>/dev/null
  done
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null; done
  sleep 1
  for f in "$WORK"/run/slurmd.pid "$WORK"/run/slurmctld.pid "$WORK"/run/munged.pid; do
    [ -f "$f" ] && kill -9 "$(cat "$f")" 2>/dev/null
  done
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

mkdir -p "$WORK"/{etc,run,log,state,spool/slurmd-localhost,munge,data}
USER_NAME=$(id -un)

# munge: a fresh key and a daemon on a socket of our own.
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chmod 711 "$WORK/munge"
chmod 400 "$WORK/munge/munge.key"
SOCKET="$WORK/munge/munge.socket"
munged --force --key-file="$WORK/munge/munge.key" --socket="$SOCKET" --pid-file="$WORK/run/munged.pid" \
  --log-file="$WORK/log/munged.log" --seed-file="$WORK/munge/munged.seed" >"$WORK/log/munged.out" 2>&1 \
  || fail "munged did not start: $(cat "$WORK/log/munged.out")"
for _ in $(seq 50); do [ -S "$SOCKET" ] && break; sleep 0.1; done
[ -S "$SOCKET" ] || fail "munged socket did not appear"

# Ports of our own so that other Slurm instances on the machine do not interfere.
BASE=$(( 20000 + (RANDOM % 20000) ))
cat >"$WORK/etc/slurm.conf" <<EOF
ClusterName=gg-test
SlurmctldHost=localhost
SlurmctldPort=$BASE
SlurmdPort=$((BASE + 1))
SlurmUser=$USER_NAME
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmdParameters=config_overrides
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool/slurmd-%n
SlurmctldPidFile=$WORK/run/slurmctld.pid
SlurmdPidFile=$WORK/run/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MaxArraySize=1001
InactiveLimit=0
KillWait=5
MinJobAge=300
NodeName=localhost CPUs=2 RealMemory=1000 State=UNKNOWN
PartitionName=gg Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
echo "#" >"$WORK/etc/cgroup.conf"
export SLURM_CONF="$WORK/etc/slurm.conf"

slurmctld -f "$SLURM_CONF" -i >"$WORK/log/slurmctld.out" 2>&1 || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" -N localhost >"$WORK/log/slurmd.out" 2>&1 || fail "slurmd did not start"
state=""
for _ in $(seq 120); do
  state=$(sinfo -h -N -n localhost -o %t 2>/dev/null | head -n1)
  [ "$state" = "idle" ] && break
  sleep 0.5
done
[ "$state" = "idle" ] || fail "the node did not become idle (state '$state')"
echo "slurm is up: node localhost idle"

# A small manifest: three pictures (one of them a failing job) and fast options.
cd "$WORK/data"
"$GG" example-image tshirt --height 200 --out tshirt.png || fail "example-image"
"$GG" example-image dress --height 200 --out dress.png || fail "example-image"
echo "not a picture" >broken.png
echo '{"mesh_samples": 800, "guide_samples": 800, "views": 1, "view_size": 64}' >fast.json
cat >jobs.jsonl <<'EOF'
{"image": "tshirt.png", "template": "tshirt", "out": "a_tshirt", "options": {"iterations": 20, "texture-size": 64, "config": "fast.json", "weight": {"2d": 0}}}
{"image": "dress.png", "template": "dress", "out": "b_dress", "options": {"iterations": 20, "texture-size": 64, "config": "fast.json", "weight": {"2d": 0}}}
{"image": "broken.png", "out": "c_broken", "options": {"iterations": 20, "config": "fast.json", "weight": {"2d": 0}}}
EOF

"$GG" batch jobs.jsonl --out-root "$WORK/out" --slurm --array-size 2 >"$WORK/log/batch.out" 2>&1
rc=$?
cat "$WORK/log/batch.out"
[ "$rc" -eq 3 ] || fail "batch --slurm exited $rc, expected 3 (one job fails)"
grep -q "submitted to Slurm as array job" "$WORK/log/batch.out" || fail "no submission line"
S="$WORK/out/summary.json"
[ -f "$S" ] || fail "no merged summary"
python3 - "$S" <<'EOF' || fail "merged summary wrong"
import json, sys
s = json.load(open(sys.argv[1]))
jobs = {j["id"]: j for j in s["jobs"]}
assert s["sharding"]["tasks"] == 2 and s["sharding"]["slurm_job_id"], s["sharding"]
assert s["sharding"]["missing_shards"] == [], s["sharding"]
assert [j["id"] for j in s["jobs"]] == ["a_tshirt", "b_dress", "c_broken"], list(jobs)
for k in ("a_tshirt", "b_dress"):
    assert jobs[k]["status"] == "done", jobs[k]
    assert 0.3 < jobs[k]["silhouette_iou"] <= 1.0, jobs[k]
    assert jobs[k]["texture_mae"] is not None, jobs[k]
assert jobs["c_broken"]["status"] == "failed", jobs["c_broken"]
assert "broken.png" in jobs["c_broken"]["error"], jobs["c_broken"]
assert s["counts"] == {"total": 3, "done": 2, "failed": 1, "interrupted": 0, "pending": 0}, s["counts"]
print("merged summary ok:", s["counts"])
EOF
for f in summary.csv index.html slurm/batch.sbatch shards/shard-0000.json shards/shard-0001.json; do
  [ -f "$WORK/out/$f" ] || fail "missing $f"
done
grep -q -- "--array=0-1" "$WORK/out/slurm/batch.sbatch" || fail "script has no --array=0-1"

# Second pass: --no-wait returns at once; finished jobs are skipped by the tasks; --collect merges.
before=$(stat -c %Y "$WORK/out/a_tshirt/report.json")
"$GG" batch jobs.jsonl --out-root "$WORK/out" --slurm --no-wait --retry-failed >"$WORK/log/nowait.out" 2>&1 \
  || fail "batch --slurm --no-wait exited $?"
cat "$WORK/log/nowait.out"
JOB=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['job_id'])" "$WORK/out/slurm/submission.json")
for _ in $(seq 240); do
  [ -z "$(squeue -h -j "$JOB" 2>/dev/null)" ] && break
  sleep 0.5
done
[ -z "$(squeue -h -j "$JOB" 2>/dev/null)" ] || fail "array job $JOB did not finish"
"$GG" batch jobs.jsonl --out-root "$WORK/out" --collect >"$WORK/log/collect.out" 2>&1
rc=$?
cat "$WORK/log/collect.out"
[ "$rc" -eq 3 ] || fail "--collect exited $rc, expected 3"
[ "$(stat -c %Y "$WORK/out/a_tshirt/report.json")" = "$before" ] || fail "a finished job was run again"
python3 - "$S" "$JOB" <<'EOF' || fail "collected summary wrong"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["sharding"]["slurm_job_id"] == sys.argv[2], s["sharding"]
jobs = {j["id"]: j for j in s["jobs"]}
assert jobs["a_tshirt"]["status"] == "done" and not jobs["a_tshirt"]["ran"], jobs["a_tshirt"]
assert jobs["c_broken"]["status"] == "failed" and jobs["c_broken"]["attempts"] == 2, jobs["c_broken"]
print("collected summary ok")
EOF
echo "PASS"
