#!/bin/bash
# shipped check, old (f51cc10, its own export) vs final (its own export), alternating, one core
O=/work/main/bench/results/edge/s21-final-head; mkdir -p $O /tmp/e21f
py=/work/main/.venv/bin/python
for r in 1 2 3; do for S in 145 146 147 148 149 122 124; do for v in old new; do
  src=/work/snap-base; [ $v = new ] && src=/work/main
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  (cd $src && env -i PATH=/usr/bin:/bin PYTHONPATH=$src OMP_NUM_THREADS=1 taskset -c 0 $py -m cml.edge /tmp/e21f/tank-$v-s$S.edge --bench --json $O/tank-s$S-$v-r$r.json > /dev/null 2>&1)
  echo "tank-s$S $v r$r load $load $($py -c "import json,sys; d=json.load(open(sys.argv[1])); print(round(d['median_ms_per_step'],3), round(d['p99_ms_per_step'],3), d['agreement'], round(d['peak_rss_mb'],1), d['torch_imported'])" $O/tank-s$S-$v-r$r.json)"
done; done; done > $O/shipped.txt
echo done > $O/done
