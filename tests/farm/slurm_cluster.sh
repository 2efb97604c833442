#!/usr/bin/env bash
# A throw-away single-node Slurm cluster on this machine, for tests and trying out
# `dermis farm`: munged, slurmctld and slurmd in the foreground (-D / -F) with every file
# (configuration, keys, sockets, state, spool, logs) in one folder and free TCP ports, so
# that several clusters can run side by side. No cgroups (proctrack/linuxproc, task/none).
#
#   tests/farm/slurm_cluster.sh start DIR   start the daemons; prints "SLURM_CONF=DIR/slurm.conf"
#   tests/farm/slurm_cluster.sh stop DIR    stop exactly the daemons started in DIR (by PID)
#
# Requires root (slurmd launches jobs as their user) and the Debian packages slurmctld,
# slurmd, slurm-client and munge. Exit status 0 ok, 1 failure (with the daemons' logs).
set -euo pipefail

cmd="${1:-}"
dir="${2:-}"
if [ -z "$cmd" ] || [ -z "$dir" ]; then
  echo "usage: $0 start|stop DIR" >&2
  exit 2
fi

# Whether a PID names a live (not zombie) process: PID 1 may reap late, so a killed
# daemon can linger as a zombie that kill -0 still reports.
alive() {
  local pid="$1" state
  [ -r "/proc/$pid/stat" ] || return 1
  state="$(sed -e 's/^.*) //' "/proc/$pid/stat" | cut -d' ' -f1)"
  [ "$state" != "Z" ] && [ "$state" != "X" ]
}

stop() {
  local f pid
  for f in slurmd slurmctld munged; do
    [ -f "$dir/$f.started" ] || continue
    pid="$(cat "$dir/$f.started")"
    if alive "$pid"; then kill -TERM "$pid" 2>/dev/null || true; fi
  done
  for f in slurmd slurmctld munged; do
    [ -f "$dir/$f.started" ] || continue
    pid="$(cat "$dir/$f.started")"
    for _ in $(seq 1 100); do alive "$pid" || break; sleep 0.1; done
    if alive "$pid"; then kill -KILL "$pid" 2>/dev/null || true; fi
    rm -f "$dir/$f.started"
  done
}

free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()'
}

fail() {
  echo "slurm_cluster: $*" >&2
  for log in munged slurmctld slurmd; do
    [ -f "$dir/$log.log" ] && { echo "--- $log.log" >&2; tail -n 30 "$dir/$log.log" >&2; }
  done
  stop
  exit 1
}

if [ "$cmd" = "stop" ]; then
  stop
  exit 0
fi
[ "$cmd" = "start" ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
for b in munged slurmctld slurmd sinfo; do
  command -v "$b" >/dev/null || { echo "slurm_cluster: $b not found (apt-get install slurmctld slurmd slurm-client munge)" >&2; exit 1; }
done

mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"
# munged refuses sockets in folders that others cannot traverse (mktemp -d makes 0700).
p="$dir"
while [ "$p" != "/" ]; do chmod go+rx "$p" 2>/dev/null || true; p="$(dirname "$p")"; done
mkdir -p "$dir/munge" "$dir/state" "$dir/spool"
chmod 755 "$dir/munge"
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 600 "$dir/munge/munge.key"

host="$(hostname -s)"
ctld_port="$(free_port)"
slurmd_port="$(free_port)"
cpus="$(nproc)"
cat > "$dir/slurm.conf" <<CONF
ClusterName=dermistest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# why: cred_expire also delays a requeued job (default 120 s); local launches take well under it
AuthInfo=socket=$dir/munge/munge.socket,cred_expire=10
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2,bf_interval=1
JobRequeue=1
ReturnToService=2
MinJobAge=600
KillWait=2
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
MessageTimeout=20
NodeName=$host NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
cat > "$dir/cgroup.conf" <<CONF
CgroupPlugin=autodetect
IgnoreSystemd=yes
CONF

munged -F --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
  --pid-file="$dir/munge/munged.pid" --seed-file="$dir/munge/munged.seed" --log-file="$dir/munged.log" \
  >"$dir/munged.out" 2>&1 &
echo $! > "$dir/munged.started"
for _ in $(seq 1 50); do [ -S "$dir/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$dir/munge/munge.socket" ] || fail "munged did not start"

export SLURM_CONF="$dir/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" >"$dir/slurmctld.out" 2>&1 &
echo $! > "$dir/slurmctld.started"
slurmd -D -f "$SLURM_CONF" -N "$host" >"$dir/slurmd.out" 2>&1 &
echo $! > "$dir/slurmd.started"

# Ready when the node is idle.
for _ in $(seq 1 300); do
  state="$(sinfo -h -N -o '%t' 2>/dev/null | head -n1 || true)"
  if [ "$state" = "idle" ]; then
    echo "SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  alive "$(cat "$dir/slurmctld.started")" || fail "slurmctld exited"
  alive "$(cat "$dir/slurmd.started")" || fail "slurmd exited"
  sleep 0.2
done
fail "the node did not become idle within 60 s (state: ${state:-none})"
