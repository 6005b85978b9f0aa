#!/usr/bin/env bash
# Times the README's quick start on a clean clone: a fresh virtual environment and
# `pip install -e ".[test]"`, then `snakemake --cores 2` (the default workflow), and writes
# the two wall times with the machine and its load to results/benchmarks/workflow_time.json
# (the console output of the run beside it, workflow_time.log). The README quotes this file.
#
#   benchmarks/workflow_time.sh [SOURCE [REVISION]]
#
# SOURCE is the repository to clone (default: this checkout), REVISION what to check out
# (default: its HEAD). Takes about 10 minutes on 2 cores; other load on the machine lengthens
# it, which is why the load averages before and after are recorded with the times.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
SOURCE=${1:-$ROOT}
REVISION=${2:-$(git -C "$SOURCE" rev-parse HEAD)}
OUT_DIR="$ROOT/results/benchmarks"
OUT="$OUT_DIR/workflow_time.json"
LOG="$OUT_DIR/workflow_time.log"
mkdir -p "$OUT_DIR"

SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/sheared-workflow-time.XXXXXX")
trap 'rm -rf "$SCRATCH"' EXIT

load() { cut -d' ' -f1-3 /proc/loadavg; }
now() { date +%s.%N; }

LOAD_BEFORE=$(load)
STARTED_AT=$(date -u +%Y-%m-%dT%H:%M:%SZ)

git clone --quiet "$SOURCE" "$SCRATCH/sheared"
git -C "$SCRATCH/sheared" checkout --quiet "$REVISION"
cd "$SCRATCH/sheared"
DESCRIBE=$(git describe --tags --always --dirty)

echo "== install (fresh venv, pip install -e .[test]) in $SCRATCH" | tee "$LOG"
t0=$(now)
python3 -m venv "$SCRATCH/venv"
# shellcheck disable=SC1091
source "$SCRATCH/venv/bin/activate"
python -m pip install --quiet -e ".[test]" 2>&1 | grep -v "is ignored: it is neither" || true
INSTALL_S=$(python -c "print(round($(now) - $t0, 1))")
LOAD_AFTER_INSTALL=$(load)

echo "== snakemake --cores 2" | tee -a "$LOG"
t0=$(now)
set +e
snakemake --cores 2 >>"$LOG" 2>&1
STATUS=$?
set -e
WORKFLOW_S=$(python -c "print(round($(now) - $t0, 1))")
LOAD_AFTER=$(load)
JOBS=$(grep -Eo '[0-9]+ of [0-9]+ steps \(100%\) done' "$LOG" | tail -1 || true)
# the CPU seconds of every rule (Snakemake's benchmark files): what the wall time is made of,
# and the wall time an idle machine would need at best (their sum over the two cores)
COST_TABLE=$(python -m sheared.cost results/benchmarks/rules 2>/dev/null || true)
CPU_S=$(printf '%s\n' "$COST_TABLE" | awk -F'|' '/\*\*total\*\*/ {gsub(/ /, "", $6); print $6}')
CPU_S=${CPU_S:-null}
printf '== per-rule cost\n%s\n' "$COST_TABLE" >>"$LOG"

python - "$OUT" <<EOF
import json, os, platform, sys
def cpu_model():
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor()
def mem_gb():
    for line in open("/proc/meminfo"):
        if line.startswith("MemTotal"):
            return round(int(line.split()[1]) / 1024**2, 1)
result = {
    "what": "README quick start on a clean clone: fresh venv + pip install -e .[test], then snakemake --cores 2 (default config)",
    "date": "$STARTED_AT",
    "git_describe": "$DESCRIBE",
    "revision": "$REVISION",
    "install_s": $INSTALL_S,
    "workflow_s": $WORKFLOW_S,
    "workflow_exit_status": $STATUS,
    "workflow_jobs": "$JOBS",
    "rules_cpu_s": $CPU_S,
    "machine": {
        "nproc": os.cpu_count(),
        "cpu_model": cpu_model(),
        "mem_total_gb": mem_gb(),
        "platform": platform.platform(),
        "python": platform.python_version(),
    },
    "load_average_1_5_15": {
        "before": "$LOAD_BEFORE",
        "after_install": "$LOAD_AFTER_INSTALL",
        "after": "$LOAD_AFTER",
    },
    "console_log": "results/benchmarks/workflow_time.log",
}
tmp = sys.argv[1] + ".tmp"
with open(tmp, "w") as fh:
    json.dump(result, fh, indent=2)
    fh.write("\n")
os.replace(tmp, sys.argv[1])
EOF
echo "== install ${INSTALL_S} s, workflow ${WORKFLOW_S} s (exit ${STATUS}); load ${LOAD_BEFORE} -> ${LOAD_AFTER}"
echo "== wrote $OUT; the run's last 30 lines:"
tail -n 30 "$LOG"
exit "$STATUS"
