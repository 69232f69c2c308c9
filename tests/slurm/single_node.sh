#!/usr/bin/env bash
# A real single-node Slurm on this machine, for the `bedmix study --scheduler slurm` test
# (tests/slurm/test_slurm_study.sh) and for trying a cluster study by hand. Not a mock: Debian's
# slurm-wlm (slurmctld, slurmd, sbatch, squeue, scancel) and munge, as on a cluster's node.
#
#   bash tests/slurm/single_node.sh start    # installs what is missing, starts munged, slurmctld,
#                                            # slurmd; waits until the node is idle
#   bash tests/slurm/single_node.sh stop     # stops the daemons it started
#   bash tests/slurm/single_node.sh status   # sinfo and squeue (exit 0), or "not running" (exit 1)
#   bash tests/slurm/single_node.sh env      # prints `export SLURM_CONF=...` (for eval)
#   bash tests/slurm/single_node.sh logs     # the daemons' logs (for diagnosing a failure)
#
# Needs root (apt-get, the daemons). Every command is idempotent: start on a running Slurm only
# waits for the node, stop on a stopped one does nothing. The configuration and the daemons' state
# live in one folder, $BEDMIX_SLURM_DIR (default /var/tmp/bedmix-slurm), and the clients find it
# through SLURM_CONF, so a Slurm configured in /etc/slurm is neither read nor changed.
#
# The configuration is the smallest that runs job arrays on one node in a container: no cgroups
# (proctrack/linuxproc finds a task's processes through /proc, task/none binds nothing), no
# accounting database (sacct is not available; squeue and the case folders say what ran), root as
# SlurmUser, the node reached at 127.0.0.1 so that no name needs to resolve.
set -euo pipefail

dir=${BEDMIX_SLURM_DIR:-/var/tmp/bedmix-slurm}
conf=$dir/slurm.conf
node=$(hostname -s)
export SLURM_CONF=$conf

say() { echo "single_node.sh: $*" >&2; }

need_root() {
  if [[ $(id -u) != 0 ]]; then
    say "needs root (apt-get and the Slurm daemons); run it with sudo or as root"
    exit 2
  fi
}

install_missing() {
  local missing=()
  command -v munged >/dev/null || missing+=(munge)
  for exe in slurmctld slurmd sbatch; do
    command -v "$exe" >/dev/null || { missing+=(slurm-wlm); break; }
  done
  if ((${#missing[@]})); then
    say "installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

pid_alive() { [[ -f $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

munge_works() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }

start_munge() {
  if munge_works; then return; fi
  # Debian's package creates the key on install; a key copied away or deleted is made again.
  if [[ ! -s /etc/munge/munge.key ]]; then
    install -d -o munge -g munge -m 0700 /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
  fi
  install -d -o munge -g munge -m 0755 /run/munge
  install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
  # munged runs as its own user, as the init script would start it (no systemd in a container).
  runuser -u munge -- /usr/sbin/munged
  touch "$dir/munged.started-here"  # so that stop ends only a munged this script started
  for _ in $(seq 50); do munge_works && return; sleep 0.2; done
  say "munged did not start; its log:"
  tail -n 30 /var/log/munge/munged.log >&2 || true
  exit 1
}

write_config() {
  local cpus mem_mb
  cpus=$(nproc)
  # slurmd marks the node invalid if it has less memory than configured; 95 % of the total leaves
  # room for how the kernel and slurmd count it.
  mem_mb=$(free -m | awk '/^Mem:/ { print int($2 * 0.95) }')
  mkdir -p "$dir/ctld" "$dir/slurmd" "$dir/log"
  cat > "$conf.tmp" <<EOF
# Written by tests/slurm/single_node.sh: one node ($node), for tests and trials.
ClusterName=bedmix-single
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
ReturnToService=2
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$dir/slurmd
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  if [[ -f $conf ]] && cmp -s "$conf" "$conf.tmp"; then
    rm "$conf.tmp"
  else
    mv "$conf.tmp" "$conf"
  fi
}

node_state() { sinfo -h -N -n "$node" -o %T 2>/dev/null | head -n 1; }

show_logs() {
  for f in "$dir/log/slurmctld.log" "$dir/log/slurmd.log" /var/log/munge/munged.log; do
    [[ -f $f ]] || continue
    echo "---- last lines of $f" >&2
    tail -n 40 "$f" >&2
  done
}

start() {
  need_root
  install_missing
  mkdir -p "$dir"
  start_munge
  write_config
  if ! pid_alive "$dir/slurmctld.pid"; then slurmctld -f "$conf"; fi
  if ! pid_alive "$dir/slurmd.pid"; then slurmd -f "$conf" -N "$node"; fi
  # The node registers within seconds; a node left down or drained by an earlier run (a daemon
  # killed, a changed configuration) is brought back.
  local state=""
  for _ in $(seq 120); do
    state=$(node_state || true)
    case $state in
      idle*|mixed*|allocated*) echo "single_node.sh: Slurm is up: node $node $state (export SLURM_CONF=$conf)" >&2; return 0 ;;
      down*|drain*|drained*) scontrol update nodename="$node" state=resume >/dev/null 2>&1 || true ;;
    esac
    sleep 0.5
  done
  say "the node did not become idle within 60 s (state: '${state:-unknown}')"
  show_logs
  exit 1
}

stop_daemon() {
  local name=$1 pidfile=$2 pid
  pid_alive "$pidfile" || return 0
  pid=$(cat "$pidfile")
  kill "$pid"
  for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  say "$name (pid $pid) did not stop on SIGTERM in 10 s; sending SIGKILL"
  kill -9 "$pid" 2>/dev/null || true
}

stop() {
  need_root
  # Jobs still queued or running are cancelled first, so that no task outlives its slurmd.
  if pid_alive "$dir/slurmctld.pid"; then scancel --full --quiet --user=root 2>/dev/null || true; fi
  stop_daemon slurmd "$dir/slurmd.pid"
  stop_daemon slurmctld "$dir/slurmctld.pid"
  if [[ -f $dir/munged.started-here ]]; then
    stop_daemon munged /run/munge/munged.pid
    rm -f "$dir/munged.started-here"
  fi
  say "stopped"
}

status() {
  if pid_alive "$dir/slurmctld.pid"; then
    sinfo -N
    squeue
  else
    echo "not running"
    return 1
  fi
}

case ${1:-} in
  start) start ;;
  stop) stop ;;
  status) status ;;
  env) echo "export SLURM_CONF=$conf" ;;
  logs) show_logs ;;
  *) echo "usage: $0 start|stop|status|env|logs" >&2; exit 2 ;;
esac
