#!/usr/bin/env bash
# One shard of an exorehab campaign, run as one task of a Slurm job array.
#
# Array task I of an array of N tasks (--array=0-(N-1)) runs
#   exorehab campaign SPEC -o OUT/shard-I --shard I/N --jobs CPUS
# where CPUS is the task's --cpus-per-task (SLURM_CPUS_PER_TASK, 1 by default): the campaign runs
# that many cases at once inside the task, so ask for as many CPUs per task as cases you want run
# in parallel on one node (each case is one single-threaded simulation).
# The shard directory is the campaign's resumable output: a task that is resubmitted, requeued or
# rerun on the same OUT skips the cases it already finished.
#
# Usually submitted by scripts/slurm/submit.sh (which also submits the merge job); by hand:
#   sbatch --array=0-9 --cpus-per-task=4 -p PARTITION -A ACCOUNT -t 02:00:00 \
#     scripts/slurm/campaign.sbatch /shared/spec.yaml /shared/out [SHARDS [EXOREHAB_BIN]]
#
# Arguments, each falling back to the environment variable of the same name:
#   SPEC          the campaign spec (YAML); must be readable from the compute nodes
#   OUT           the campaign's output directory, on a file system shared with the compute nodes
#   SHARDS        the number of shards N; default SLURM_ARRAY_TASK_COUNT, which is only right for
#                 a whole 0-(N-1) array: pass it when resubmitting some tasks (--array=3,7)
#   EXOREHAB_BIN  the exorehab executable (absolute path); default `exorehab` on PATH
# EXOREHAB_CAMPAIGN_ARGS: extra arguments for `exorehab campaign` (e.g. --keep-logs).
# Partition, account, time limit and memory are the cluster's business: give them to sbatch
# (command line or SBATCH_* variables); the directives below are only defaults.
# Slurm copies this script to the node's spool directory before running it, so it cannot find
# the repository relative to itself: every path it uses comes from its arguments or environment.
#
#SBATCH --job-name=exorehab-campaign
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

die() {
  echo "campaign.sbatch: error: $*" >&2
  exit 2
}

spec="${1:-${SPEC:-}}"
out="${2:-${OUT:-}}"
shards="${3:-${SHARDS:-}}"
bin="${4:-${EXOREHAB_BIN:-}}"

[ -n "${SLURM_ARRAY_TASK_ID:-}" ] ||
  die "SLURM_ARRAY_TASK_ID is not set: submit this script as a job array (sbatch --array=0-(N-1))"
task="$SLURM_ARRAY_TASK_ID"
[ -n "$spec" ] || die "no campaign spec: pass SPEC as the first argument or set SPEC"
[ -n "$out" ] || die "no output directory: pass OUT as the second argument or set OUT"
[ -f "$spec" ] && [ -r "$spec" ] || die "campaign spec '$spec' is not a readable file on $(hostname)"

if [ -z "$bin" ]; then
  bin="$(command -v exorehab || true)"
  [ -n "$bin" ] || die "no exorehab executable: pass it as the fourth argument, set EXOREHAB_BIN or put exorehab on PATH"
fi
[ -x "$bin" ] || die "exorehab executable '$bin' is missing or not executable on $(hostname)"

if [ -z "$shards" ]; then
  shards="${SLURM_ARRAY_TASK_COUNT:?}"
  # The count is the shard count only for a full 0-(N-1) array (no step, no subset).
  if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-}" != "$((shards - 1))" ]; then
    die "array ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} with ${shards} tasks is not 0-$((shards - 1)): pass the shard count N as the third argument (or SHARDS)"
  fi
fi
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || die "shard count '$shards' is not a positive integer"
[ "$task" -lt "$shards" ] || die "array task $task is outside 0-$((shards - 1)) ($shards shards)"

jobs="${SLURM_CPUS_PER_TASK:-1}"
extra=()
if [ -n "${EXOREHAB_CAMPAIGN_ARGS:-}" ]; then
  read -r -a extra <<<"$EXOREHAB_CAMPAIGN_ARGS"
fi

mkdir -p "$out"
echo "campaign.sbatch: job ${SLURM_ARRAY_JOB_ID:-?}_${task} on $(hostname), $(date -Is)"
echo "campaign.sbatch: shard $task/$shards of $spec -> $out/shard-$task, $jobs case(s) at once"
exec "$bin" campaign "$spec" -o "$out/shard-$task" --shard "$task/$shards" --jobs "$jobs" "${extra[@]}"
