#!/usr/bin/env bash
# Runs an exorehab campaign on a Slurm cluster: one job array of SHARDS tasks, one shard each
# (campaign.sbatch), then one merge job (merge.sbatch) that starts only when every task succeeded
# (--dependency=afterok:ARRAY_JOB_ID) and writes OUT/merged, identical to one unsharded run.
#
# Usage: scripts/slurm/submit.sh [--wait] SPEC OUT [SHARDS] [SBATCH_ARGS...]
#   SPEC         the campaign spec (YAML)
#   OUT          the output directory: OUT/shard-I (one per array task), OUT/merged (the result),
#                OUT/logs (each task's and the merge's Slurm output). It must be on a file system
#                that the compute nodes share with this machine (home, project or scratch space),
#                and so must SPEC and the exorehab executable.
#   SHARDS       the number of array tasks (default 4)
#   SBATCH_ARGS  given to both sbatch calls, after this script's own options (so they win): the
#                lab's partition, account, time limit, QOS..., e.g.
#                  -p compute -A rehab-lab -t 01:00:00 --cpus-per-task=8
#                --cpus-per-task=C runs C cases at once in each task (campaign --jobs C; default 1).
#   --wait       block until the merge job ends; exit with its exit code (non-zero when a shard
#                failed and the merge was therefore cancelled). Anywhere on the line.
# Environment: EXOREHAB_BIN, the exorehab executable (default: this checkout's build/exorehab,
# else `exorehab` on PATH); EXOREHAB_CAMPAIGN_ARGS, extra `exorehab campaign` arguments.
#
# Prints the array job id, the merge job id and where the result will be. Resume: submit again with
# the same SPEC, OUT and SHARDS; each task skips the cases its shard already finished, and the merge
# replaces OUT/merged. Keep SHARDS unchanged when resuming: a shard directory belongs to one split.
# A failed task leaves the merge job unsatisfiable; it is cancelled (--kill-on-invalid-dep=yes).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

usage() {
  awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "${BASH_SOURCE[0]}" >&2
  exit 2
}
die() {
  echo "submit.sh: error: $*" >&2
  exit 2
}

wait_for_merge=false
args=()
for a in "$@"; do
  case "$a" in
    --wait) wait_for_merge=true ;;
    -h | --help) usage ;;
    *) args+=("$a") ;;
  esac
done
[ ${#args[@]} -ge 2 ] || usage
spec="${args[0]}"
out="${args[1]}"
shards=4
rest=("${args[@]:2}")
if [ ${#rest[@]} -gt 0 ] && [[ "${rest[0]}" =~ ^[0-9]+$ ]]; then
  shards="${rest[0]}"
  rest=("${rest[@]:1}")
fi
[ "$shards" -ge 1 ] 2>/dev/null || die "SHARDS must be a positive integer, not '$shards'"

command -v sbatch >/dev/null || die "sbatch not found: run this on a machine that submits Slurm jobs"
[ -f "$spec" ] || die "campaign spec '$spec' not found"
spec="$(realpath "$spec")"

bin="${EXOREHAB_BIN:-}"
if [ -z "$bin" ]; then
  if [ -x "$here/../../build/exorehab" ]; then
    bin="$here/../../build/exorehab"
  else
    bin="$(command -v exorehab || true)"
  fi
fi
[ -n "$bin" ] && [ -x "$bin" ] ||
  die "no exorehab executable (${bin:-none found}): build it or set EXOREHAB_BIN"
bin="$(realpath "$bin")"

mkdir -p "$out/logs" # Slurm does not create the directory of --output: a job would fail silently
out="$(realpath "$out")"

# Absolute paths throughout, and the jobs run in OUT (not in this shell's directory, which may
# not exist on the compute nodes).
array_out="$(sbatch --parsable --array="0-$((shards - 1))" --chdir="$out" \
  --output="$out/logs/campaign-%A_%a.out" "${rest[@]}" \
  "$here/campaign.sbatch" "$spec" "$out" "$shards" "$bin")" ||
  die "submitting the shard array failed (sbatch output above)"
array_id="${array_out%%;*}"
[[ "$array_id" =~ ^[0-9]+$ ]] || die "unexpected sbatch output: '$array_out'"
echo "submit.sh: array job $array_id: $shards shard(s) of $spec (logs: $out/logs/campaign-${array_id}_*.out)"

merge_args=(--parsable --dependency="afterok:$array_id" --kill-on-invalid-dep=yes --chdir="$out"
  --output="$out/logs/merge-%j.out" "${rest[@]}" "$here/merge.sbatch" "$out" "$shards" "$bin")
merge_failed() {
  echo "submit.sh: error: submitting the merge job failed; the shards still run. Merge them later with" >&2
  echo "  sbatch --dependency=afterok:$array_id ${rest[*]} $here/merge.sbatch $out $shards $bin" >&2
  exit 2
}

if ! $wait_for_merge; then
  merge_out="$(sbatch "${merge_args[@]}")" || merge_failed
  merge_id="${merge_out%%;*}"
  echo "submit.sh: merge job $merge_id: runs when job $array_id has succeeded (log: $out/logs/merge-$merge_id.out)"
  echo "submit.sh: result will be in $out/merged"
  exit 0
fi

# sbatch --wait prints the job id at submission, then blocks until the job ends: run it in the
# background to report the id first.
id_file="$(mktemp)"
trap 'rm -f "$id_file"' EXIT
trap 'echo "submit.sh: interrupted; the jobs go on (squeue --me; scancel $array_id ${merge_id:-} stops them)" >&2; exit 130' INT TERM
sbatch --wait "${merge_args[@]}" >"$id_file" &
sbatch_pid=$!
merge_id=""
while kill -0 "$sbatch_pid" 2>/dev/null && [ -z "$merge_id" ]; do
  merge_id="$(sed -n '1{s/;.*//;p;}' "$id_file")"
  [ -n "$merge_id" ] || sleep 0.2
done
rc=0
waited=false
if [ -z "$merge_id" ]; then # sbatch ended before the loop saw its output
  wait "$sbatch_pid" || rc=$?
  waited=true
  merge_id="$(sed -n '1{s/;.*//;p;}' "$id_file")"
  [ -n "$merge_id" ] || merge_failed
fi
rc_file="$out/logs/merge-$merge_id.rc"
# A job id can come back after the controller's state was reset: no stale exit code.
$waited || rm -f "$rc_file"
echo "submit.sh: merge job $merge_id: runs when job $array_id has succeeded (log: $out/logs/merge-$merge_id.out)"
echo "submit.sh: result will be in $out/merged; waiting for job $merge_id to end"
$waited || wait "$sbatch_pid" || rc=$?

# sbatch --wait reports 0 for a merge cancelled before it started (a shard failed), or whose
# record slurmctld already purged: the exit code the merge job itself wrote is the authority.
if [ -f "$rc_file" ]; then
  job_rc="$(cat "$rc_file")"
  [ "$rc" -ne 0 ] || rc="${job_rc:-1}"
else
  echo "submit.sh: error: merge job $merge_id did not run: a shard failed (job $array_id), see $out/logs/campaign-${array_id}_*.out" >&2
  [ "$rc" -ne 0 ] || rc=1
fi
if [ "$rc" -eq 0 ]; then
  echo "submit.sh: done: $out/merged"
else
  echo "submit.sh: error: the campaign did not complete (exit code $rc); logs in $out/logs. Fix the cause, then submit again to resume." >&2
fi
exit "$rc"
