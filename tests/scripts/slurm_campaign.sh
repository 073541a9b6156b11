#!/usr/bin/env bash
# scripts/slurm on a real Slurm: starts a private single-node cluster (Debian's slurm-wlm and
# munge, every file under one temporary directory, daemons on 127.0.0.1 and on ports free at run
# time), checks it with a trivial 3-task array, then runs the smoke campaign through
# `scripts/slurm/submit.sh --wait` as 3 shards plus the merge job, runs the same spec locally, and
# requires the two results to be identical (tests/scripts/campaign_compare.py).
# Whatever happens, the trap cancels the jobs and stops the daemons it started (nothing is left
# running; if this shell is killed with SIGKILL, a detached watchdog does it). Every wait is
# bounded. Skipped (77) when not root, when slurm/munge is not installed, or when this exorehab
# has no `campaign` command (after the cluster check).
# EXOREHAB_SLURM_TEST_KEEP=1 keeps the temporary directory (configuration, logs, results).
set -euo pipefail

skip() {
  echo "SKIP: $*"
  exit 77
}

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
source_dir="${EXOREHAB_SOURCE_DIR:?EXOREHAB_SOURCE_DIR must point to the exorehab sources}"
python=/usr/bin/python3
PATH="$PATH:/usr/sbin:/sbin"

[ "$(id -u)" -eq 0 ] ||
  skip "the private Slurm cluster needs root (slurmd runs as root to launch jobs)"
for tool in munged munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
  command -v "$tool" >/dev/null ||
    skip "$tool not found: install Debian's slurm-wlm and munge (scripts/setup-deps.sh)"
done
[ -x "$python" ] || skip "$python not found"

# A test run inside a Slurm job (or with the user's Slurm defaults) must not leak its settings
# (SLURM_CONF, SBATCH_PARTITION, SLURM_CPUS_PER_TASK...) into the private cluster.
while IFS= read -r var; do unset "$var"; done < <(
  compgen -e | grep -E '^(SLURM|SBATCH|SALLOC|SRUN|SQUEUE|SINFO|SCONTROL|SCANCEL|SACCT)_' || true)

# munged requires every directory above its socket to be searchable by all (0755), and the
# socket path must fit in sun_path (108 bytes): a short directory under /tmp, or /var/tmp when
# /tmp is mounted noexec (slurmd runs each batch script from its spool directory).
base=""
for dir in /tmp /var/tmp; do
  if ! findmnt -no OPTIONS --target "$dir" 2>/dev/null | tr ',' '\n' | grep -qx noexec; then
    base="$dir"
    break
  fi
done
[ -n "$base" ] || skip "/tmp and /var/tmp are mounted noexec: slurmd could not run the job scripts"
umask 022
tmp="$(mktemp -d "$base/exorehab-slurm.XXXXXX")"
chmod 0755 "$tmp"
cd "$tmp"
mkdir -p munge-key munge-run state spool log jobs
chmod 0700 munge-key
node="$(hostname -s)"
daemons=() # "name pid pidfile" of each daemon started, in start order
bg_pid=""  # the long command under way (see run)
failed_step=""

dump_logs() {
  local f
  for f in "$tmp"/log/*; do
    [ -s "$f" ] || continue
    # A daemon's stderr repeats its log file; it matters when the log was never opened.
    case "$f" in *.stderr) [ ! -s "${f%.stderr}.log" ] || continue ;; esac
    echo "----- ${f#"$tmp"/} (last 40 lines)"
    tail -n 40 "$f"
  done
}

# Whether process $1 has a file under $tmp open.
has_open_file() {
  local fd
  for fd in /proc/"$1"/fd/*; do
    case "$(readlink "$fd" 2>/dev/null)" in "$tmp"/*) return 0 ;; esac
  done
  return 1
}

# This test's processes: command line, working directory or an open file under $tmp
# (slurmstepd overwrites its environment with its title, but keeps slurmd's log open). In python:
# forking per process of the machine is slow (seconds under gVisor).
cat >"$tmp/procs.py" <<'EOF'
"""`list TMP PID`: prints the pids of the processes under TMP, but PID's and its own.
`watchdog TMP PID`: detaches (out of the test's process tree); once PID, the test's shell, is gone
without having removed TMP (killed by SIGKILL: no trap ran), stops those processes, removes TMP."""
import os, shutil, signal, sys, time


def ours(tmp, skip):
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        if int(pid) in skip:
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                args = f.read().decode(errors="replace").split("\0")
            links = [os.readlink(f"/proc/{pid}/cwd")]
            links += [os.readlink(f"/proc/{pid}/fd/{fd}") for fd in os.listdir(f"/proc/{pid}/fd")]
        except OSError:
            continue  # gone, or not ours to look at
        if any(tmp + "/" in a for a in args) or any(l == tmp or l.startswith(tmp + "/") for l in links):
            found.append(int(pid))
    return found


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def watchdog(tmp, shell):
    if os.fork():
        os._exit(0)
    os.setsid()
    if os.fork():
        os._exit(0)
    null = os.open(os.devnull, os.O_RDWR)
    for fd in range(3):
        os.dup2(null, fd)
    os.closerange(3, 1024)  # above all, not the test's output: ctest waits for it to close
    with open(os.path.join(tmp, "watchdog.pid"), "w") as f:
        f.write(f"{os.getpid()}\n")
    while alive(shell):
        time.sleep(1)
    if not os.path.isdir(tmp):
        return  # the test cleaned up
    for sig, grace in ((signal.SIGTERM, 5), (signal.SIGKILL, 5)):
        pids = ours(tmp, {os.getpid()})
        for pid in pids:
            try:
                os.kill(pid, sig)
            except OSError:
                pass
        deadline = time.time() + grace
        while time.time() < deadline and any(alive(pid) for pid in pids):
            time.sleep(0.2)
    shutil.rmtree(tmp, ignore_errors=True)


mode, tmp, pid = sys.argv[1], sys.argv[2], int(sys.argv[3])
if mode == "list":
    print(*ours(tmp, {pid, os.getpid(), os.getppid()}), sep="\n")
else:
    watchdog(tmp, pid)
EOF
ours() { "$python" "$tmp/procs.py" list "$tmp" $$; }

# Our slurmstepd processes (one per running job step), which outlive slurmd.
stepds() {
  local pid
  for pid in $(pgrep -x slurmstepd); do
    if has_open_file "$pid"; then echo "$pid"; fi
  done
}

# Stops pid $1 with SIGTERM, then SIGKILL after $2 seconds, and reaps it if it is our child.
stop_pid() {
  local pid="$1" limit="$2" i
  alive() { [ -e "/proc/$pid" ] && [ "$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null)" != Z ]; }
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < limit * 10; i++)); do
    alive || break # a dead child stays a zombie (state Z) until it is waited for
    sleep 0.1
  done
  if alive; then
    echo "warning: pid $pid did not stop on SIGTERM within ${limit}s; killing it" >&2
    kill -KILL "$pid" 2>/dev/null || true
  fi
  wait "$pid" 2>/dev/null || true
}

cleanup() {
  local rc=$? i pid pids
  set +e
  exec 1>&3 2>&4 # a signal may arrive while a command's output is redirected
  trap - EXIT INT TERM HUP
  cd /
  if [ -s "$tmp/watchdog.pid" ]; then kill "$(cat "$tmp/watchdog.pid")" 2>/dev/null; fi
  if [ -n "$bg_pid" ]; then stop_pid "$bg_pid" 5; fi
  if [ ${#daemons[@]} -gt 0 ]; then
    # Jobs first: slurmstepd and the job's processes outlive slurmd if it is stopped first.
    # (Every client call is bounded: a hung slurmctld makes them retry for long.)
    if [ -n "${SLURM_CONF:-}" ] && [ -f "$tmp/slurmctld.pid" ]; then
      timeout 10 scancel --quiet --user="$(id -un)" 2>/dev/null
      local deadline=$((SECONDS + 30))
      while [ "$SECONDS" -lt "$deadline" ]; do
        [ -z "$(timeout 5 squeue -h -o %i 2>/dev/null)" ] && [ -z "$(stepds)" ] && break
        sleep 0.2
      done
    fi
    # Then the daemons, last started first: the pid in its pid file, and the pid it started with.
    for ((i = ${#daemons[@]} - 1; i >= 0; i--)); do
      read -r name pid pidfile <<<"${daemons[i]}"
      pids="$pid"
      if [ -s "$pidfile" ] && [ "$(cat "$pidfile")" != "$pid" ]; then pids="$(cat "$pidfile") $pid"; fi
      for pid in $pids; do stop_pid "$pid" 10; done
    done
  fi
  for pid in $(ours); do
    echo "warning: killing leftover process $pid: $(tr '\0' ' ' 2>/dev/null <"/proc/$pid/cmdline")" >&2
    kill -KILL "$pid" 2>/dev/null
    rc=$((rc == 0 ? 1 : rc))
  done
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    echo "FAILED${failed_step:+ at: $failed_step}; daemon logs follow"
    dump_logs
  fi
  if [ "${EXOREHAB_SLURM_TEST_KEEP:-0}" = 1 ]; then
    echo "kept $tmp"
  else
    rm -rf "$tmp"
  fi
  exit "$rc"
}
exec 3>&1 4>&2
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP

fail() {
  echo "error: $*" >&2
  exit 1
}

# Waits up to $1 seconds for the command "$2..." to succeed; fails naming $failed_step otherwise,
# and at once if the daemon started last has exited.
wait_for() {
  local limit="$1" deadline=$((SECONDS + $1)) last="${daemons[${#daemons[@]} - 1]}" name pid
  shift
  while [ "$SECONDS" -lt "$deadline" ]; do
    if "$@" >/dev/null 2>&1; then return 0; fi
    read -r name pid _ <<<"$last"
    if ! kill -0 "$pid" 2>/dev/null || [ "$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null)" = Z ]; then
      fail "$failed_step: $name exited (its log follows)"
    fi
    sleep 0.2
  done
  fail "$failed_step: not ready after $limit s"
}

# Runs "$@" in the background and waits for it: a signal to this shell is then handled at once
# (bash runs traps only between foreground commands).
run() {
  local rc=0
  "$@" 3>&- 4>&- &
  bg_pid=$!
  wait "$bg_pid" || rc=$?
  bg_pid=""
  return "$rc"
}

# Starts daemon $1 (pid file $2) in the foreground mode "$3...", in the background.
start_daemon() {
  local name="$1" pidfile="$2"
  shift 2
  "$@" </dev/null >"$tmp/log/$name.stderr" 2>&1 3>&- 4>&- &
  daemons+=("$name $! $pidfile")
}

# If this shell is killed outright (SIGKILL: no trap runs), the watchdog stops the rest.
"$python" "$tmp/procs.py" watchdog "$tmp" $$ </dev/null >/dev/null 2>&1 3>&- 4>&-

# ---- munge: own key, socket, pid, log and seed files
failed_step="munged start"
if command -v mungekey >/dev/null; then
  mungekey --create --keyfile="$tmp/munge-key/munge.key"
else
  dd if=/dev/urandom of="$tmp/munge-key/munge.key" bs=1024 count=1 status=none
fi
chmod 0400 "$tmp/munge-key/munge.key"
socket="$tmp/munge-run/munge.socket"
# -F: stays in the foreground (a child of this shell) and logs to stderr, not to --log-file.
start_daemon munged "$tmp/munge-run/munged.pid" munged -F --socket="$socket" --key-file="$tmp/munge-key/munge.key" \
  --pid-file="$tmp/munge-run/munged.pid" --log-file="$tmp/log/munged.log" \
  --seed-file="$tmp/munge-run/munged.seed"
munge_ok() { timeout 5 munge -n -S "$socket" | timeout 5 unmunge -S "$socket"; }
wait_for 10 munge_ok

# ---- slurm.conf; free ports are picked now, so a stale cluster never collides
read -r ctld_port slurmd_port < <("$python" -c '
import socket
s = [socket.socket(), socket.socket()]
for x in s:
    x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
mem_mb=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024 * 9 / 10))
cat >"$tmp/slurm.conf" <<EOF
ClusterName=exorehab$$x$RANDOM
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
KillWait=5
# sbatch --wait polls every 2 s only when MinJobAge <= 4 (else 2, 8, 32 s...)
MinJobAge=4
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$mem_mb State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$tmp/slurm.conf"

failed_step="slurmctld start"
start_daemon slurmctld "$tmp/slurmctld.pid" slurmctld -D -f "$SLURM_CONF"
ctld_up() { timeout 5 scontrol ping | grep -q 'is UP'; }
wait_for 20 ctld_up

failed_step="slurmd start (node $node idle)"
start_daemon slurmd "$tmp/slurmd.pid" slurmd -D -N "$node" -f "$SLURM_CONF"
node_idle() { [ "$(timeout 5 sinfo -h -N -n "$node" -o %T)" = idle ]; }
wait_for 30 node_idle
echo "cluster up: node $node ($(nproc) CPUs), slurmctld 127.0.0.1:$ctld_port, slurmd 127.0.0.1:$slurmd_port"

# ---- the cluster runs a trivial array
failed_step="trivial array job"
run timeout 60 sbatch --wait --quiet --array=0-2 --output="$tmp/jobs/trivial-%a.out" \
  --wrap 'echo "$SLURM_ARRAY_TASK_ID"'
for i in 0 1 2; do
  [ "$(cat "$tmp/jobs/trivial-$i.out" 2>/dev/null)" = "$i" ] ||
    fail "array task $i wrote '$(cat "$tmp/jobs/trivial-$i.out" 2>/dev/null)', not '$i'"
done
echo "trivial 3-task array: ok"

# ---- the smoke campaign: 3 shards plus the merge on Slurm, against one local run
failed_step="campaign set-up"
# (CLI11 answers --help after an unknown subcommand with the top-level help.)
timeout 20 "$bin" campaign --help 2>/dev/null | grep -q -- --shard ||
  skip "this exorehab ($bin) has no campaign command (the Slurm cluster itself works)"
spec="$source_dir/configs/campaigns/smoke.yaml"
compare="$source_dir/tests/scripts/campaign_compare.py"
[ -f "$spec" ] || fail "smoke spec $spec not found"
[ -f "$compare" ] || fail "$compare not found"

failed_step="campaign on Slurm (submit.sh --wait)"
start=$SECONDS
if ! run timeout 150 bash "$source_dir/scripts/slurm/submit.sh" --wait \
  "$spec" "$tmp/slurm" 3 --time=10 >"$tmp/submit.out" 2>&1; then
  cat "$tmp/submit.out"
  timeout 10 squeue 2>&1
  for f in "$tmp"/slurm/logs/*.out; do
    [ -f "$f" ] && echo "----- $f" && tail -n 40 "$f"
  done
  fail "the Slurm campaign failed"
fi
cat "$tmp/submit.out"
echo "campaign on Slurm: $((SECONDS - start)) s"
for i in 0 1 2; do
  [ -d "$tmp/slurm/shard-$i" ] || fail "no shard directory $tmp/slurm/shard-$i"
done

failed_step="campaign run locally"
start=$SECONDS
run timeout 120 "$bin" campaign "$spec" -o "$tmp/local" --jobs 2 >"$tmp/local.out" 2>&1 ||
  { cat "$tmp/local.out"; fail "the local campaign failed"; }
echo "campaign locally: $((SECONDS - start)) s"

failed_step="comparison of the merged Slurm result with the local one"
run timeout 60 "$python" "$compare" "$tmp/slurm/merged" "$tmp/local" ||
  fail "the merged Slurm result differs from the local run (above)"
echo "merged Slurm result identical to the local run"
