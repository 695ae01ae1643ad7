#!/usr/bin/env bash
# The shipped check, `python -m cml.edge FILE --bench`, old then new source, alternating, one core each, as a user runs it.
#   bench/edge_shipped_old_vs_new.sh OLD_SRC NEW_SRC OUT_DIR REPS FILE.edge [FILE.edge ...]
# Writes OUT_DIR/<file>-<old|new>-r<R>.json (the reports) and prints one line per run: the load average before it,
# the process's CPU seconds (user, system; loading included) and the report's median ms, agreement, peak RSS MB, torch.
set -euo pipefail
old=$1 new=$2 out=$3 reps=$4; shift 4
py=$(cd "$(dirname "$0")/.." && pwd)/.venv/bin/python
for r in $(seq 1 "$reps"); do
  for f in "$@"; do
    name=$(basename "$f" .edge)
    for v in old new; do
      src=$old; [ "$v" = new ] && src=$new
      json="$out/$name-$v-r$r.json"
      load=$(cut -d' ' -f1-3 /proc/loadavg)
      cpu=$( { cd "$src" && env -i PATH=/usr/bin:/bin PYTHONPATH="$src" OMP_NUM_THREADS=1 /usr/bin/time -f "%U %S" \
               taskset -c 0 "$py" -m cml.edge "$f" --bench --json "$json" >/dev/null; } 2>&1 )
      echo "$name $v r$r load $load cpu_s $cpu $("$py" -c "import json,sys; d=json.load(open(sys.argv[1])); print(round(d['median_ms_per_step'], 3), d['agreement'], round(d['peak_rss_mb'], 1), d['torch_imported'])" "$json")"
    done
  done
done
