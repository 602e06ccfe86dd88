#!/usr/bin/env bash
# `pinhole measure` over a lab's stacks as a Slurm job array: each array task
# measures its share of a list of stack files into its own table, and a last
# job (run after the array) concatenates the tables, the CSV header once.
#
#   ls /data/run42/*.ome.tif > stacks.txt
#   tools/slurm-measure.sh stacks.txt out/ 50 -- --table csv --jobs 4 --min-object-um3 10
#
# submits a 50-task array (sbatch --array=0-49), each task running
#   pinhole measure --output out/part-TASK.csv [OPTIONS] FILES...
# on every 50th file of the list from its index on, then the join job, which
# writes out/table.csv and lists in out/failed-tasks.txt the tasks whose
# stacks did not all measure (exit 1: their errors are in out/part-TASK.log).
# PINHOLE=/path/to/pinhole picks the executable (default: pinhole on PATH);
# SBATCH_ARGS="--partition=... --time=..." passes options to both sbatch calls.
set -euo pipefail

if [ $# -lt 3 ]; then
  sed -n '2,17p' "$0" >&2
  exit 2
fi
list=$(realpath "$1")
out=$(realpath -m "$2")
tasks=$3
shift 3
[ "${1:-}" = -- ] && shift
[ -f "$list" ] || { echo "slurm-measure: $list: no such file list" >&2; exit 2; }
[[ "$tasks" =~ ^[1-9][0-9]*$ ]] || { echo "slurm-measure: TASKS must be a positive number" >&2; exit 2; }
mkdir -p "$out"
pinhole=${PINHOLE:-pinhole}
ext=csv
for a in "$@"; do [ "$a" = jsonl ] && ext=jsonl; done
options=$(printf '%q ' "$@")

# One task: the list's lines TASK+1, TASK+1+TASKS, ... (awk: 1-based lines).
array_job=$(sbatch --parsable ${SBATCH_ARGS:-} --array=0-$((tasks - 1)) --job-name=pinhole-measure \
  --output="$out/part-%a.log" --wrap="
    mapfile -t files < <(awk -v t=\$SLURM_ARRAY_TASK_ID -v n=$tasks 'NF && (NR - 1) % n == t' '$list')
    [ \${#files[@]} -gt 0 ] || exit 0
    exec '$pinhole' measure --no-progress --output '$out/part-'\$SLURM_ARRAY_TASK_ID.$ext $options \"\${files[@]}\"")

# The join: every part in task order, the CSV header from the first only.
sbatch --parsable ${SBATCH_ARGS:-} --dependency=afterany:"$array_job" --job-name=pinhole-measure-join \
  --output="$out/join.log" --wrap="
    cd '$out'
    parts=\$(ls part-*.$ext 2>/dev/null | sort -t- -k2 -n)
    : > table.$ext
    first=1
    for p in \$parts; do
      if [ $ext = csv ] && [ \$first = 0 ]; then tail -n +2 \"\$p\" >> table.$ext; else cat \"\$p\" >> table.$ext; fi
      first=0
    done
    sacct -n -X -j $array_job -o JobID,ExitCode | awk '\$2 != \"0:0\" {print \$1}' > failed-tasks.txt
    echo \"table.$ext: \$(wc -l < table.$ext) lines from \$(echo \$parts | wc -w) parts\""
echo "submitted array job $array_job ($tasks tasks) and its join; the table will be $out/table.$ext"
