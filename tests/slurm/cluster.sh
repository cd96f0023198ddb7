# A throw-away single-node Slurm cluster for tests, sourced by bash scripts:
#   cluster_start DIR   munged, slurmctld and slurmd on localhost; every key,
#                       socket, config, state, spool, log and pid file in DIR;
#                       exports SLURM_CONF so the Slurm commands use it
#   cluster_stop        stops the daemons it started (by their pids)
# It reads nothing from /etc/slurm or /etc/munge and writes nothing there.
# Unix sockets (munged's, slurmd's in its spool) must fit in 108 bytes: where DIR
# is too deep for that, they go to a mktemp folder under /tmp, removed by cluster_stop.
# Needs slurm-wlm and munge (toolchain/bootstrap installs them) and root (the
# daemons run as SlurmUser=root).

cluster_need() {
  local t
  for t in munged mungekey slurmctld slurmd sbatch squeue scontrol scancel sinfo; do
    command -v "$t" >/dev/null || PATH=$PATH:/usr/sbin command -v "$t" >/dev/null || {
      echo "slurm test: '$t' not found: install slurm-wlm and munge (toolchain/bootstrap does)" >&2
      return 1
    }
  done
  export PATH=$PATH:/usr/sbin
  [ "$(id -u)" -eq 0 ] || { echo "slurm test: needs root (the test cluster runs its daemons as root)" >&2; return 1; }
}

# A TCP port nothing listens on now.
cluster_free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

cluster_wait() {  # cluster_wait WHAT CMD...: up to 30 s for CMD to succeed
  local what=$1 i
  shift
  for i in $(seq 1 150); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.2
  done
  echo "slurm test: $what did not come up; logs in $CLUSTER_DIR/log:" >&2
  tail -n 20 "$CLUSTER_DIR"/log/* >&2 || true
  return 1
}

cluster_start() {
  cluster_need || return 1
  CLUSTER_DIR=$(realpath -m "$1")
  CLUSTER_PIDS=()
  rm -rf "$CLUSTER_DIR"
  mkdir -p "$CLUSTER_DIR"/{munge,state,log,run}
  # The longest socket path: slurmd's step sockets, spool/NODE_JOBID.STEPID.
  CLUSTER_SOCKETS=$CLUSTER_DIR
  CLUSTER_TMP=
  if [ ${#CLUSTER_DIR} -gt 69 ]; then  # + /spool/localhost_JOBID.STEPID (38) <= 107
    CLUSTER_TMP=$(mktemp -d /tmp/arcpilot-slurm.XXXXXX)
    CLUSTER_SOCKETS=$CLUSTER_TMP
  fi
  mkdir -p "$CLUSTER_SOCKETS"/{sock,spool}
  chmod 711 "$CLUSTER_DIR"/munge "$CLUSTER_SOCKETS"/sock
  mungekey --create --keyfile="$CLUSTER_DIR/munge/munge.key" || return 1
  chmod 400 "$CLUSTER_DIR/munge/munge.key"
  munged --foreground --force --key-file="$CLUSTER_DIR/munge/munge.key" --socket="$CLUSTER_SOCKETS/sock/munge" \
    --pid-file="$CLUSTER_DIR/munge/munged.pid" --log-file="$CLUSTER_DIR/log/munged.log" \
    --seed-file="$CLUSTER_DIR/munge/munged.seed" 2>>"$CLUSTER_DIR/log/munged.out" &
  CLUSTER_PIDS+=($!)
  cluster_wait munged munge --socket="$CLUSTER_SOCKETS/sock/munge" --no-input || return 1

  local ctld_port slurmd_port
  ctld_port=$(cluster_free_port)
  slurmd_port=$(cluster_free_port)
  cat >"$CLUSTER_DIR/slurm.conf" <<CONF
ClusterName=arcpilot-test
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$CLUSTER_SOCKETS/sock/munge
StateSaveLocation=$CLUSTER_DIR/state
SlurmdSpoolDir=$CLUSTER_SOCKETS/spool
SlurmctldPidFile=$CLUSTER_DIR/run/slurmctld.pid
SlurmdPidFile=$CLUSTER_DIR/run/slurmd.pid
SlurmctldLogFile=$CLUSTER_DIR/log/slurmctld.log
SlurmdLogFile=$CLUSTER_DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$CLUSTER_DIR/slurm.conf
  slurmctld -D -i >"$CLUSTER_DIR/log/slurmctld.out" 2>&1 &
  CLUSTER_PIDS+=($!)
  cluster_wait slurmctld scontrol ping || return 1
  slurmd -D -N localhost >"$CLUSTER_DIR/log/slurmd.out" 2>&1 &
  CLUSTER_PIDS+=($!)
  cluster_wait "slurmd (node localhost idle)" sh -c 'sinfo -h -n localhost -o %t | grep -qx idle' || return 1
}

cluster_stop() {
  local i pid
  # Newest first: slurmd, slurmctld, munged.
  for ((i = ${#CLUSTER_PIDS[@]} - 1; i >= 0; i--)); do
    pid=${CLUSTER_PIDS[$i]}
    kill "$pid" 2>/dev/null || continue
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  CLUSTER_PIDS=()
  if [ -n "${CLUSTER_TMP:-}" ]; then rm -rf "$CLUSTER_TMP"; fi
  CLUSTER_TMP=
}
