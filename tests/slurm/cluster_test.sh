#!/usr/bin/env bash
# Issue 27's acceptance test on a single-node Slurm cluster started here (local_cluster.sh): a
# capture of the sample actor as 4 array tasks plus its merge, its segmentation as 2 array tasks
# plus its merge, then a synthesis in 4 frame ranges plus its assembly, checked against
# single-process runs (db verify, equal catalog rows and file bytes, byte-identical frames); then a capture whose task 1 is cancelled with scancel while it
# runs, resubmitted, merged to the same result. Stops the daemons it started and removes its
# folder. Exits 77 (skipped) without Slurm (apt-get install slurm-wlm munge) or when not root.
#   tests/slurm/cluster_test.sh [VBC]
set -euo pipefail
vbc=$(realpath "${1:-build/vbc}")
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v sbatch >/dev/null || ! command -v munged >/dev/null || [[ $(id -u) != 0 ]]; then
  echo "cluster_test: skipped (needs root and slurm-wlm + munge)"
  exit 77
fi
work=$(mktemp -d /tmp/vbc-slurm-test.XXXXXX)
cleanup() { "$here/local_cluster.sh" stop "$work/cluster" || true; rm -rf "$work"; }
trap cleanup EXIT
eval "$("$here/local_cluster.sh" start "$work/cluster")"
cd "$work"

# The folder's catalog rows (every table but $2, sorted) and its files' digests, but the slurm/
# scripts.
content() {
  /usr/bin/python3 - "$1" "${2:-}" <<'PY'
import hashlib, os, sqlite3, sys
root = sys.argv[1]
db = sqlite3.connect(f"file:{root}/catalog.sqlite?mode=ro", uri=True)
for (table,) in sorted(db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")):
    if table == sys.argv[2]: continue
    for row in sorted(repr(r) for r in db.execute(f'SELECT * FROM "{table}"')):
        print(table, hashlib.sha256(row.encode()).hexdigest())
for d, _, files in sorted(os.walk(root)):
    rel = os.path.relpath(d, root)
    if rel.split(os.sep)[0] == "slurm": continue
    for f in sorted(files):
        if f.startswith("catalog.sqlite"): continue
        print(os.path.join(rel, f), hashlib.sha256(open(os.path.join(d, f), "rb").read()).hexdigest())
PY
}
# Waits until Slurm has no job left (at most $1 seconds).
wait_jobs() {
  for _ in $(seq "$1"); do
    [[ -z $(squeue -h) ]] && return 0
    sleep 1
  done
  echo "cluster_test: jobs still queued after $1 s:" >&2; squeue >&2; return 1
}
# The segmentation records of a database, but their timing.
records() {
  /usr/bin/python3 - "$1" <<'PY'
import json, sqlite3, sys
db = sqlite3.connect(f"file:{sys.argv[1]}/catalog.sqlite?mode=ro", uri=True)
for sequence_id, summary in sorted(db.execute("SELECT sequence_id, summary FROM segmentation_sequences")):
    record = json.loads(summary)
    del record["summary"]["seconds"]
    print(sequence_id, json.dumps(record, sort_keys=True))
PY
}
frames() { for f in "$1"/frame_*.png; do echo "$(basename "$f") $(sha256sum < "$f")"; done; }

capture=(--actor actor.glb --rig small8 --size 160x120 --motion builtin:walk --motion builtin:wave --directions 2 --frames 4)
"$vbc" actor build --sample -o actor.glb
"$vbc" studio capture "${capture[@]}" -o single_db > /dev/null
"$vbc" slurm capture --tasks 4 "${capture[@]}" -o db
wait_jobs 300
"$vbc" slurm status db
"$vbc" db verify db
diff <(content single_db) <(content db)
echo "cluster_test: the capture in 4 array tasks + merge equals the single-process capture"

cp -a single_db single_seg
cp -a single_db seg
"$vbc" db segment single_seg > /dev/null
"$vbc" slurm segment seg --tasks 2
wait_jobs 300
"$vbc" slurm status seg
"$vbc" db verify seg
diff <(content single_seg segmentation_sequences) <(content seg segmentation_sequences)
diff <(records single_seg) <(records seg)
echo "cluster_test: the segmentation in 2 array tasks + merge equals the single-process segmentation"

"$vbc" query create --actor actor.glb --motion /usr/share/assimp/models/BVH/Boxing_Toes.bvh --camera-path orbit \
  --fps 30 --size 160x120 --frames 75:95 -o query.json
"$vbc" retrieve --db single_db --query query.json -o plan.json > /dev/null
"$vbc" synth --plan plan.json -o single_synth
"$vbc" slurm synth --tasks 4 --plan plan.json -o synth
wait_jobs 300
"$vbc" slurm status synth
diff <(frames single_synth) <(frames synth)
[[ -s synth/video.mp4 && -s synth/summary.json ]]
echo "cluster_test: the synthesis in 4 array tasks + assembly has byte-identical frames"

# Task 1 cancelled while it runs: the merge's dependency can never be met; resubmitted, the done
# shards return at once, the cancelled one resumes, and the merge gives the same catalog.
"$vbc" slurm capture --tasks 4 "${capture[@]}" -o killed_db
array=$(/usr/bin/python3 -c 'import json; print(json.load(open("killed_db/slurm/jobs.json"))["array_job"])')
for _ in $(seq 300); do
  [[ $(squeue -h -j "${array}_1" -o %T 2>/dev/null) == RUNNING ]] && break
  sleep 0.2
done
sleep 1
scancel "${array}_1"
for _ in $(seq 300); do
  [[ -z $(squeue -h -t RUNNING,COMPLETING) ]] && break
  sleep 1
done
scancel "$array" 2>/dev/null || true
scancel "$(/usr/bin/python3 -c 'import json; print(json.load(open("killed_db/slurm/jobs.json"))["final_job"])')"
wait_jobs 60
"$vbc" slurm status killed_db
[[ ! -f killed_db/catalog.sqlite ]]
"$vbc" slurm capture --tasks 4 "${capture[@]}" -o killed_db
wait_jobs 300
"$vbc" db verify killed_db
diff <(content single_db) <(content killed_db)
echo "cluster_test: a cancelled task resubmitted merges to the same catalog"
