#!/usr/bin/env bash
# A throw-away one-node Slurm cluster on this machine, for tests (run as root).
#
#   scripts/slurm-cluster.sh start STATE_DIR   install slurm-wlm + munge if missing, write a fresh
#                                              config under STATE_DIR, start munged, slurmctld and
#                                              slurmd, wait until the node is idle and a probe
#                                              job has run, print the `export SLURM_CONF=...`
#                                              line (also in STATE_DIR/env), nothing else
#                                              on stdout
#   scripts/slurm-cluster.sh stop STATE_DIR    stop the daemons by the pids recorded in STATE_DIR
#                                              and wait until they are gone
#
# Everything (config, munge key/socket/log, spool, job state, logs, pid files) lives under
# STATE_DIR; nothing in /etc or /run is written. Clients find the cluster through SLURM_CONF, and
# the munge socket through AuthInfo in that slurm.conf. `start` clears the job state of an
# earlier run in the same STATE_DIR, so each start is a fresh cluster. SLURM_CLUSTER_PORT
# (default 6817; slurmd uses the next one) moves the ports if another cluster holds them;
# SLURM_CLUSTER_MIN_JOB_AGE (default 60) is how many seconds a finished job stays known.
set -euo pipefail

usage() { echo "usage: $0 start|stop STATE_DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
cmd=$1
# Absolute, because the daemons chdir and the config must not depend on the caller's cwd.
state=$(realpath -m -- "$2")
daemons=(munged slurmctld slurmd)
# The daemons live in /usr/sbin, which a non-login root shell's PATH may lack.
export PATH=$PATH:/usr/sbin:/sbin

pid_of() { # the recorded pid of daemon $1, if that process still exists
  local f="$state/run/$1.pid" p
  [ -s "$f" ] || return 1
  p=$(tr -dc 0-9 <"$f")
  [ -n "$p" ] && kill -0 "$p" 2>/dev/null && echo "$p"
}

stop_all() {
  local d p i ids
  # Jobs first, while slurmctld and slurmd can still end them properly: slurmd leaves running
  # jobs (their slurmstepd and the job's processes) behind when it is stopped.
  if pid_of slurmctld >/dev/null && [ -e "$state/slurm.conf" ]; then
    export SLURM_CONF=$state/slurm.conf
    ids=$(squeue -h -o %A 2>/dev/null | sort -u || true)
    if [ -n "$ids" ]; then
      # shellcheck disable=SC2086
      scancel $ids 2>/dev/null || true
      # KillWait (2 s) plus the time to report back.
      for ((i = 0; i < 150; i++)); do
        [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break
        sleep 0.1
      done
    fi
  fi
  # All at once: each takes 1-2 s to exit on SIGTERM (slurmctld saves its state), and none
  # needs another to shut down. SIGKILL for any still there after 20 s.
  local pids=()
  for d in "${daemons[@]}"; do
    if p=$(pid_of "$d"); then pids+=("$p"); kill -TERM "$p" 2>/dev/null || true; fi
  done
  local left
  for ((i = 0; i < 250; i++)); do
    left=()
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && left+=("$p"); done
    ((${#left[@]} == 0)) && break
    if ((i == 200)); then
      echo "slurm-cluster: ${left[*]} ignored SIGTERM, killing" >&2
      kill -KILL "${left[@]}" 2>/dev/null || true
    fi
    sleep 0.1
  done
  if ((${#left[@]} > 0)); then
    echo "slurm-cluster: could not stop ${left[*]}" >&2
    exit 1
  fi
  for d in "${daemons[@]}"; do rm -f "$state/run/$d.pid"; done
  # Whatever job survived that (slurmctld unreachable, a job ignoring SIGKILL's wait): each
  # slurmstepd of this cluster carries our SLURM_CONF, inherited from slurmd, and shares its
  # session with the job's processes; end that session.
  local sid
  for p in $(pgrep -x slurmstepd || true); do
    tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qxF "SLURM_CONF=$state/slurm.conf" ||
      continue
    sid=$(ps -o sid= -p "$p" | tr -d ' ')
    if [ -n "$sid" ]; then pkill -KILL -s "$sid" 2>/dev/null || true; fi
  done
}

tails() { # the ends of the logs, for an error message
  local f
  for f in "$state"/log/*.log; do
    [ -e "$f" ] || continue
    echo "--- $f" >&2
    tail -n 20 "$f" >&2
  done
}

die() { echo "slurm-cluster: $*" >&2; tails; stop_all; exit 1; }

have_slurm() {
  command -v sbatch >/dev/null && command -v slurmctld >/dev/null &&
    command -v slurmd >/dev/null && command -v munged >/dev/null
}

install_packages() {
  have_slurm && return 0
  export DEBIAN_FRONTEND=noninteractive
  local log=$state/log/apt.log
  # From the package lists already there first; update them only when that fails.
  if ! apt-get install -y -qq slurm-wlm munge >"$log" 2>&1; then
    if ! { apt-get update -qq && apt-get install -y -qq slurm-wlm munge; } >>"$log" 2>&1; then
      echo "slurm-cluster: cannot install slurm-wlm and munge (apt-get, log $log):" >&2
      tail -n 20 "$log" >&2
      exit 1
    fi
  fi
  if ! have_slurm; then
    echo "slurm-cluster: slurm-wlm and munge installed but sbatch/slurmctld/slurmd/munged not on PATH" >&2
    exit 1
  fi
}

start() {
  [ "$(id -u)" -eq 0 ] || { echo "slurm-cluster: start must run as root (SlurmUser=root)" >&2; exit 1; }
  local d
  for d in "${daemons[@]}"; do
    if pid_of "$d" >/dev/null; then
      echo "slurm-cluster: $d already running from $state; run stop first" >&2
      exit 1
    fi
  done
  mkdir -p "$state"
  # munged runs as user munge and must reach its files under STATE_DIR: the directory (e.g. a
  # mktemp -d, mode 700) has to be traversable by others.
  chmod go+x "$state"
  # A fresh cluster each time: no jobs or node state from an earlier run.
  rm -rf "$state/munge" "$state/spool" "$state/run" "$state/log"
  mkdir -p "$state/spool/ctld" "$state/spool/d" "$state/run" "$state/log"
  install_packages

  local host cpus mem port m
  host=$(hostname -s)
  cpus=$(nproc)
  # The memory slurmd itself will detect, so that the node is not drained for a mismatch.
  mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
  port=${SLURM_CLUSTER_PORT:-6817}
  m=$state/munge

  # munged refuses key and socket directories that others may write, or that it does not own.
  install -d -o munge -g munge -m 755 "$m"
  dd if=/dev/urandom of="$m/munge.key" bs=1024 count=1 status=none
  chown munge:munge "$m/munge.key"
  chmod 400 "$m/munge.key"
  # --force: munged otherwise refuses to run when a directory above its files is group- or
  # world-writable without the sticky bit (a shared workspace); harmless for a test cluster.
  runuser -u munge -- munged --force --key-file="$m/munge.key" --socket="$m/munge.socket" \
    --pid-file="$m/munged.pid" --log-file="$m/munged.log" --seed-file="$m/munged.seed" \
    </dev/null >>"$state/log/munged-start.log" 2>&1 || die "munged failed to start"
  ln -sf "$m/munged.log" "$state/log/munged.log"
  cp "$m/munged.pid" "$state/run/munged.pid"

  cat >"$state/slurm.conf" <<EOF
# Written by scripts/slurm-cluster.sh: a one-node test cluster, state under $state
ClusterName=test
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$m/munge.socket
StateSaveLocation=$state/spool/ctld
SlurmdSpoolDir=$state/spool/d
SlurmctldPidFile=$state/run/slurmctld.pid
SlurmdPidFile=$state/run/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$state/plugstack.conf
# No cgroups in a container: track processes by parentage, bind nothing.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
# No accounting daemon: job history is gone once a job leaves slurmctld's memory (MinJobAge).
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
# One CPU is the unit, so two 1-CPU tasks share the node at once.
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
# The main scheduling pass every second (default 60), so a freed CPU or a met dependency
# starts the next job within about a second.
SchedulerParameters=sched_interval=1,sched_min_interval=100000,batch_sched_delay=0
JobRequeue=1
MaxArraySize=1001
ReturnToService=2
# Finished jobs stay visible to scontrol (and requeueable) this long, in seconds.
MinJobAge=${SLURM_CLUSTER_MIN_JOB_AGE:-60}
KillWait=2
InactiveLimit=0
SlurmdTimeout=30
Waittime=0
NodeName=$host CPUs=$cpus${mem:+ RealMemory=$mem} State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
  : >"$state/plugstack.conf"
  export SLURM_CONF=$state/slurm.conf
  printf 'export SLURM_CONF=%q\n' "$SLURM_CONF" >"$state/env"

  # Both daemonize and write their pid files; their output goes to logs so that a caller that
  # reads this script's stdout to the end is not held open by them.
  slurmctld -f "$SLURM_CONF" </dev/null >>"$state/log/slurmctld-start.log" 2>&1 ||
    die "slurmctld failed to start"
  slurmd -f "$SLURM_CONF" </dev/null >>"$state/log/slurmd-start.log" 2>&1 ||
    die "slurmd failed to start"

  local st='' deadline=$((SECONDS + 60)) probe
  local t0=$SECONDS
  while ((SECONDS < deadline)); do
    st=$(sinfo -h -N -n "$host" -o %T 2>/dev/null || true)
    [ "$st" = idle ] && break
    # A daemon that died (a port in use, a bad config) shows here, rather than after 60 s.
    if ((SECONDS - t0 >= 2)); then
      for d in slurmctld slurmd; do pid_of "$d" >/dev/null || die "$d is not running"; done
    fi
    sleep 0.1
  done
  [ "$st" = idle ] || die "node $host not idle after 60 s (state '${st:-none}')"
  # Idle is not yet ready: slurmctld's scheduler makes its first pass ~3 s after it starts, and
  # only a job shows that credentials and launching work. So run one to its end here.
  probe=$(sbatch --parsable -J slurm-cluster-probe --chdir="$state" -o /dev/null -e /dev/null \
    --wrap true 2>&1) || die "probe job not accepted: $probe"
  st=''
  while ((SECONDS < deadline)); do
    st=$(scontrol show job "$probe" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
    case $st in
    COMPLETED) break ;;
    PENDING | CONFIGURING | RUNNING | COMPLETING | '') sleep 0.1 ;;
    *) die "probe job $probe ended $st" ;;
    esac
  done
  [ "$st" = COMPLETED ] || die "probe job $probe not done after 60 s (state '${st:-none}')"
  for d in slurmctld slurmd; do pid_of "$d" >/dev/null || die "$d has no live pid file"; done
  cat "$state/env"
}

case "$cmd" in
start) start ;;
stop) stop_all ;;
*) usage ;;
esac
