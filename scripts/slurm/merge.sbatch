#!/usr/bin/env bash
# Merges the shards of an exorehab campaign, OUT/shard-*, into OUT/merged, as one Slurm job.
#
# Runs `exorehab campaign merge OUT/shard-0 ... OUT/shard-(N-1) -o OUT/merged`: the merged
# directory is identical to the result of one unsharded run of the campaign. The merge writes a
# fresh directory next to OUT/merged and only then replaces OUT/merged, so a failed merge leaves
# the previous result in place. It writes its exit code to OUT/logs/merge-JOBID.rc (what
# submit.sh --wait checks: the exit code of `sbatch --wait` alone cannot tell a merge that
# succeeded from one cancelled before it ran).
#
# Usually submitted by scripts/slurm/submit.sh, after the shard array succeeded
# (--dependency=afterok:ARRAY_JOB_ID); by hand:
#   sbatch --dependency=afterok:1234 -p PARTITION -A ACCOUNT -t 00:10:00 \
#     scripts/slurm/merge.sbatch /shared/out [SHARDS [EXOREHAB_BIN]]
#
# Arguments, each falling back to the environment variable of the same name:
#   OUT           the campaign's output directory (holds shard-0 ... shard-(N-1))
#   SHARDS        the number of shards N: merges exactly shard-0 ... shard-(N-1), all required;
#                 without it, every OUT/shard-* directory is merged
#   EXOREHAB_BIN  the exorehab executable (absolute path); default `exorehab` on PATH
# The merge is quick and uses one CPU.
#
#SBATCH --job-name=exorehab-merge
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

die() {
  echo "merge.sbatch: error: $*" >&2
  exit 2
}

out="${1:-${OUT:-}}"
shards="${2:-${SHARDS:-}}"
bin="${3:-${EXOREHAB_BIN:-}}"

[ -n "$out" ] || die "no output directory: pass OUT as the first argument or set OUT"
[ -d "$out" ] || die "output directory '$out' does not exist on $(hostname)"
if [ -z "$bin" ]; then
  bin="$(command -v exorehab || true)"
  [ -n "$bin" ] || die "no exorehab executable: pass it as the third argument, set EXOREHAB_BIN or put exorehab on PATH"
fi
[ -x "$bin" ] || die "exorehab executable '$bin' is missing or not executable on $(hostname)"

mkdir -p "$out/logs"
rc_file="$out/logs/merge-${SLURM_JOB_ID:-$$}.rc"
tmp="$out/merged.partial-${SLURM_JOB_ID:-$$}"
# Records the exit code (and drops a partial result) however the script ends.
finish() {
  local rc=$?
  rm -rf "$tmp"
  echo "$rc" >"$rc_file"
}
trap finish EXIT

shard_dirs=()
if [ -n "$shards" ]; then
  [[ "$shards" =~ ^[1-9][0-9]*$ ]] || die "shard count '$shards' is not a positive integer"
  for ((i = 0; i < shards; i++)); do shard_dirs+=("$out/shard-$i"); done
  for d in "$out"/shard-*/; do
    n="${d%/}"
    n="${n##*/shard-}"
    if [[ "$n" =~ ^[0-9]+$ ]] && [ "$n" -ge "$shards" ]; then
      echo "merge.sbatch: warning: ignoring ${d%/} (not one of the $shards shards)" >&2
    fi
  done
else
  while IFS= read -r n; do shard_dirs+=("$out/shard-$n"); done < <(
    for d in "$out"/shard-*/; do
      n="${d%/}"
      n="${n##*/shard-}"
      if [[ "$n" =~ ^[0-9]+$ ]]; then echo "$n"; fi
    done | sort -n)
  [ ${#shard_dirs[@]} -gt 0 ] || die "no shard directory (shard-0, shard-1, ...) in $out"
fi
missing=()
for d in "${shard_dirs[@]}"; do
  if [ ! -f "$d/summary.json" ]; then missing+=("$d"); fi
done
[ ${#missing[@]} -eq 0 ] ||
  die "${#missing[@]} of ${#shard_dirs[@]} shard(s) have no summary.json (did not finish): ${missing[*]}; resubmit the campaign to resume them"

echo "merge.sbatch: job ${SLURM_JOB_ID:-?} on $(hostname), $(date -Is)"
echo "merge.sbatch: merging ${#shard_dirs[@]} shard(s) of $out into $out/merged"
rm -rf "$tmp"
"$bin" campaign merge "${shard_dirs[@]}" -o "$tmp"
rm -rf "$out/merged.previous"
if [ -e "$out/merged" ]; then mv "$out/merged" "$out/merged.previous"; fi
mv "$tmp" "$out/merged"
rm -rf "$out/merged.previous"
echo "merge.sbatch: done: $out/merged"
