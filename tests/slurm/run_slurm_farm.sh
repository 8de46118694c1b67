#!/usr/bin/env bash
# run_slurm_farm.sh — run the Slurm render farm of docs/render-farm.md for real, on this one machine.
#
# Usage: tests/slurm/run_slurm_farm.sh TOURGEN [SCRATCH]
#   TOURGEN  the tourgen binary (e.g. build/tourgen)
#   SCRATCH  an empty (or absent) folder for everything this test writes; default a fresh
#            mktemp -d folder, removed again when the test passes (one given here is kept)
#   env TOUR=file.yaml   the tour (default: the repository's tours/factory-demo.yaml)
#   env SIZE=WxH         the frame size (default 160x90), SHARDS=N (default 4)
#   env KEEP_SCRATCH=1   keep the mktemp folder after a pass too (it is always kept on failure)
#   env FARM_TIMEOUT=s   bound on the wait for the jobs (default 1200); SLURMCTLD_PORT and
#                        SLURMD_PORT (default 16817, 16818: not the system's 6817/6818)
#
# What it does: installs Debian 12's slurm-wlm and munge with apt-get when they are missing
# (exit 77 = skipped when that is impossible: not root, no network), then starts a private
# one-node cluster entirely inside SCRATCH — a munge key and munged with its own socket, a
# slurm.conf (no cgroups, no accounting, proctrack/linuxproc, task/none), slurmctld and slurmd —
# and submits docs/render-farm.md's two sbatch lines: an array job of SHARDS `tourgen render --shard
# I/N` tasks, then `tourgen encode` with --dependency=afterok. It renders the same tour again as
# one process (render + encode), requires every frame_*.png of the two to be byte-identical
# (exit 1 otherwise), reports whether the two tour.mp4 are byte-identical, and prints the wall
# times of both and each task's Slurm overhead. The daemons are stopped on any exit.
# It takes about 2 minutes on a 2-core machine at 160x90 (plus the apt-get install, once),
# most of it the two renders of the tour's ~3,200 frames.
#
# On a real cluster there is nothing to start: no munged/slurmctld/slurmd of ours, no
# SLURM_CONF. Put the output folder on a file system every node mounts (NFS, Lustre, ...),
# make the tourgen binary (and the tour + model) available at the same path on each node, and
# submit the same two lines, with your partition (and any account/time limits):
#   jid=$(sbatch --parsable --partition=PART --array=0-7 --wrap \
#         'tourgen render /shared/tours/factory-demo.yaml --out /shared/out/tour --quiet --shard $SLURM_ARRAY_TASK_ID/8')
#   sbatch --partition=PART --dependency=afterok:$jid --wrap 'tourgen encode /shared/out/tour'
# The output folder must be absent (or one tourgen made) before the first task starts.
set -euo pipefail

export PATH="$PATH:/usr/sbin:/sbin"
export LC_ALL=C

die()  { echo "run_slurm_farm: FAIL: $*" >&2; exit 1; }
skip() { echo "run_slurm_farm: SKIP: $*" >&2; exit 77; }
say()  { echo "run_slurm_farm: $*" >&2; }

if [[ $# -lt 1 || $# -gt 2 || $1 == -h || $1 == --help ]]; then
    sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
fi

TOURGEN=$(realpath -e "$1") || die "no tourgen binary at $1"
[[ -x $TOURGEN ]] || die "$TOURGEN is not executable"
script_dir=$(cd "$(dirname "$0")" && pwd)
TOUR=$(realpath -e "${TOUR:-$script_dir/../../tours/factory-demo.yaml}") || die "no tour file"
SIZE=${SIZE:-160x90}
SHARDS=${SHARDS:-4}
[[ $SHARDS =~ ^[1-9][0-9]*$ ]] || die "SHARDS must be a positive number"
for p in "$TOURGEN" "$TOUR"; do
    [[ $p != *"'"* ]] || die "paths with a single quote are not supported: $p"
done

# ---- 1. slurm-wlm and munge ----------------------------------------------------------------
[[ $(id -u) -eq 0 ]] || skip "needs root (slurmd runs jobs as root here, apt-get installs)"
missing=0
for c in slurmctld slurmd sbatch squeue sinfo scontrol scancel munged; do
    command -v "$c" >/dev/null 2>&1 || missing=1
done
if [[ $missing -eq 1 ]]; then
    command -v apt-get >/dev/null 2>&1 || skip "slurm-wlm/munge missing and no apt-get"
    say "installing slurm-wlm and munge with apt-get"
    export DEBIAN_FRONTEND=noninteractive
    timeout 600 apt-get update -q >/dev/null 2>&1 || skip "apt-get update failed (no network?)"
    timeout 900 apt-get install -y -q --no-install-recommends slurm-wlm munge >/dev/null 2>&1 \
        || skip "apt-get install slurm-wlm munge failed"
    for c in slurmctld slurmd sbatch munged; do
        command -v "$c" >/dev/null 2>&1 || skip "$c still missing after apt-get install"
    done
fi

# ---- 2. the scratch folder and the private cluster -----------------------------------------
own_scratch=0
if [[ $# -eq 2 ]]; then
    mkdir -p "$2"
    SCRATCH=$(realpath -e "$2")
    [[ -z $(ls -A "$SCRATCH") ]] || die "$SCRATCH is not empty (give an empty or absent folder)"
else
    SCRATCH=$(mktemp -d /tmp/tourgen-slurm.XXXXXX)
    own_scratch=1
fi
chmod 755 "$SCRATCH"

FARM=$SCRATCH/farm           # the array job's output folder (absent: tourgen makes it)
SINGLE=$SCRATCH/single       # the one-process render's
JOBS=$SCRATCH/jobs           # sbatch output, timestamps and exit codes of the wrapped commands
ETC=$SCRATCH/etc
MUNGE=$SCRATCH/munge
SL=$SCRATCH/slurm
mkdir -p "$JOBS" "$ETC" "$SL/state" "$SL/spool" "$SL/log" "$SL/run"
mkdir -m 700 "$MUNGE"
MUNGE_SOCKET=$MUNGE/munge.socket
(( ${#MUNGE_SOCKET} < 100 )) || die "scratch path too long for a unix socket: $MUNGE_SOCKET"

munged_pid="" slurmctld_pid="" slurmd_pid="" jids=()
stepds_before=" $(pgrep -x slurmstepd | tr '\n' ' ' || true) "   # any other cluster's, left alone

new_stepds() {   # the slurmstepd processes that were not there before we started
    local p out=""
    for p in $(pgrep -x slurmstepd || true); do [[ $stepds_before == *" $p "* ]] || out+="$p "; done
    echo "$out"
}

stop_pid() {   # stop_pid NAME PID: SIGTERM, wait ≤ 20 s, then SIGKILL
    local name=$1 pid=$2 i
    [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null || return 0
    kill -TERM "$pid" 2>/dev/null || true
    for ((i = 0; i < 100; i++)); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.2
    done
    say "$name ($pid) ignored SIGTERM, killing it"
    kill -KILL "$pid" 2>/dev/null || true
}

cleanup() {
    local rc=$? i
    set +e
    trap - EXIT INT TERM
    if [[ -n $slurmctld_pid ]] && kill -0 "$slurmctld_pid" 2>/dev/null && ((${#jids[@]})); then
        scancel "${jids[@]}" 2>/dev/null
        for ((i = 0; i < 60; i++)); do   # ≤ 30 s for cancelled jobs' steps to end
            [[ -z $(squeue -h -o %i 2>/dev/null) ]] && break
            sleep 0.5
        done
    fi
    stop_pid slurmd "$slurmd_pid"
    stop_pid slurmctld "$slurmctld_pid"
    stop_pid munged "$munged_pid"
    for ((i = 0; i < 50; i++)); do   # ≤ 10 s for our jobs' slurmstepd to be gone (reaped)
        [[ -z $(new_stepds) ]] && break
        sleep 0.2
    done
    [[ -z $(new_stepds) ]] || say "warning: slurmstepd still there: $(new_stepds)"
    if [[ $rc -ne 0 && $rc -ne 77 ]]; then
        say "failed with exit status $rc"
        for f in "$SL"/log/*.log "$MUNGE"/munged.log; do
            [[ -s $f ]] && { echo "---- last lines of $f" >&2; tail -n 15 "$f" >&2; }
        done
    fi
    if [[ $own_scratch -eq 1 ]]; then
        if [[ $rc -eq 0 && -z ${KEEP_SCRATCH:-} ]]; then
            rm -rf -- "$SCRATCH"
        else
            say "kept the scratch folder $SCRATCH"
        fi
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# munge: a fresh key and a munged of our own, on its own socket
dd if=/dev/urandom of="$MUNGE/munge.key" bs=1024 count=1 status=none
chmod 400 "$MUNGE/munge.key"
munged --foreground --force --socket="$MUNGE_SOCKET" --key-file="$MUNGE/munge.key" \
    --pid-file="$MUNGE/munged.pid" --log-file="$MUNGE/munged.log" \
    --seed-file="$MUNGE/munged.seed" >>"$MUNGE/munged.out" 2>&1 &
munged_pid=$!
for ((i = 0; i < 50; i++)); do [[ -S $MUNGE_SOCKET ]] && break; sleep 0.2; done
[[ -S $MUNGE_SOCKET ]] || { cat "$MUNGE/munged.out" >&2; die "munged did not start"; }
if command -v munge >/dev/null 2>&1; then
    munge --socket="$MUNGE_SOCKET" -n | unmunge --socket="$MUNGE_SOCKET" >/dev/null \
        || die "munge credentials do not round-trip"
fi

# slurm.conf. What it took on this machine (a container): munged runs as root only with
# --force; clients, slurmstepd and cred/munge find our munged through AuthInfo=socket=;
# NodeAddr=127.0.0.1 (the node's name need not resolve); kill_invalid_depend (else a failed
# shard leaves the afterok encode pending for ever); MinJobAge keeps finished jobs visible to
# scontrol (no accounting storage, so no sacct); no cgroup.conf, proctrack/linuxproc.
HOST=$(hostname -s)
CPUS=$(nproc)
mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' | head -n 1)
[[ -n $mem ]] || mem=$(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo)
MEM=$((mem * 95 / 100))
CTLD_PORT=${SLURMCTLD_PORT:-16817}
SLURMD_PORT=${SLURMD_PORT:-16818}
CONF=$ETC/slurm.conf
cat >"$CONF" <<EOF
# Written by tests/slurm/run_slurm_farm.sh: a private one-node cluster, no cgroups, no accounting.
ClusterName=tourgen-test
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
SchedulerType=sched/backfill
SchedulerParameters=kill_invalid_depend
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=3600
StateSaveLocation=$SL/state
SlurmdSpoolDir=$SL/spool/%n
SlurmctldPidFile=$SL/run/slurmctld.pid
SlurmdPidFile=$SL/run/slurmd.pid
SlurmctldLogFile=$SL/log/slurmctld.log
SlurmdLogFile=$SL/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=farm Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$CONF

slurmctld -D -c -f "$CONF" >>"$SL/log/slurmctld.out" 2>&1 &
slurmctld_pid=$!
for ((i = 0; i < 60; i++)); do   # ≤ 30 s
    scontrol ping 2>/dev/null | grep -q 'is UP' && break
    kill -0 "$slurmctld_pid" 2>/dev/null || { cat "$SL/log/slurmctld.out" >&2; die "slurmctld exited"; }
    sleep 0.5
done
scontrol ping 2>/dev/null | grep -q 'is UP' || die "slurmctld does not answer"
slurmd -D -f "$CONF" >>"$SL/log/slurmd.out" 2>&1 &
slurmd_pid=$!

# ---- 3. wait for the node to be idle --------------------------------------------------------
state=""
for ((i = 0; i < 120; i++)); do   # ≤ 60 s
    kill -0 "$slurmd_pid" 2>/dev/null || { cat "$SL/log/slurmd.out" >&2; die "slurmd exited"; }
    state=$(sinfo -h -N -n "$HOST" -o %T 2>/dev/null | head -n 1)
    [[ $state == idle ]] && break
    sleep 0.5
done
[[ $state == idle ]] || { sinfo -R >&2; die "node $HOST is '$state', not idle, after 60 s"; }
say "cluster up: node $HOST, $CPUS CPUs, ${MEM} MB, munge socket $MUNGE_SOCKET"

# ---- 4. the farm: docs/render-farm.md's two sbatch lines ----------------------------------
now() { date +%s.%N; }
# Each wrapped command records its own start/end time and exit status in $JOBS.
render_cmd="date +%s.%N >'$JOBS'/render_\$SLURM_ARRAY_TASK_ID.start; \
'$TOURGEN' render '$TOUR' --out '$FARM' --quiet --shard \$SLURM_ARRAY_TASK_ID/$SHARDS --size $SIZE; \
rc=\$?; date +%s.%N >'$JOBS'/render_\$SLURM_ARRAY_TASK_ID.end; \
echo \$rc >'$JOBS'/render_\$SLURM_ARRAY_TASK_ID.rc; exit \$rc"
encode_cmd="date +%s.%N >'$JOBS'/encode.start; '$TOURGEN' encode '$FARM' --quiet; \
rc=\$?; date +%s.%N >'$JOBS'/encode.end; echo \$rc >'$JOBS'/encode.rc; exit \$rc"

t_submit=$(now)
jid=$(sbatch --parsable --array=0-$((SHARDS - 1)) --job-name=tourgen-render \
    --chdir="$SCRATCH" --output="$JOBS/render_%a.out" --wrap "$render_cmd")
jid=${jid%%;*}
jids+=("$jid")
ejid=$(sbatch --parsable --dependency=afterok:"$jid" --job-name=tourgen-encode \
    --chdir="$SCRATCH" --output="$JOBS/encode.out" --wrap "$encode_cmd")
ejid=${ejid%%;*}
jids+=("$ejid")
say "submitted render array job $jid (${SHARDS} tasks) and encode job $ejid"

show_failed() {   # print the outputs of the jobs, then fail
    local f
    for f in "$JOBS"/*.out; do
        [[ -e $f ]] && { echo "---- $f" >&2; cat "$f" >&2; }
    done
    scontrol show job "$jid" >&2 || true
    scontrol show job "$ejid" >&2 || true
    die "$*"
}

job_states() {   # "STATE EXITCODE" of every task of job $1 (array tasks or the job itself)
    scontrol -o show job "$1" 2>/dev/null |
        sed -n 's/.*JobState=\([A-Z_]*\).* ExitCode=\([0-9:]*\).*/\1 \2/p'
}

deadline=$(( $(date +%s) + ${FARM_TIMEOUT:-1200} ))   # ≤ 20 min
while :; do
    if [[ -z $(squeue -h -j "$jid,$ejid" -o %i 2>/dev/null) ]] && [[ -e $JOBS/encode.rc ]]; then
        break
    fi
    # A failed shard leaves the encode never runnable (kill_invalid_depend cancels it): stop early.
    for ((k = 0; k < SHARDS; k++)); do
        if [[ -e $JOBS/render_$k.rc && $(cat "$JOBS/render_$k.rc") != 0 ]]; then
            show_failed "render task ${jid}_$k exited $(cat "$JOBS/render_$k.rc")"
        fi
    done
    if job_states "$jid" | grep -Evq '^(PENDING|RUNNING|COMPLETING|COMPLETED|CONFIGURING) '; then
        show_failed "a render task did not complete: $(job_states "$jid" | tr '\n' ',')"
    fi
    if job_states "$ejid" | grep -Evq '^(PENDING|RUNNING|COMPLETING|COMPLETED|CONFIGURING) '; then
        show_failed "the encode job did not complete: $(job_states "$ejid")"
    fi
    (( $(date +%s) < deadline )) || show_failed "the farm did not finish in ${FARM_TIMEOUT:-1200} s"
    sleep 1
done
t_farm_done=$(cat "$JOBS/encode.end")

# Slurm's own view: sacct when accounting is on, otherwise scontrol's job records (MinJobAge).
if sacct -n -X -j "$jid,$ejid" -o JobID,State,ExitCode >"$JOBS/sacct.txt" 2>/dev/null &&
   [[ -s $JOBS/sacct.txt ]]; then
    checked_by=sacct
    if grep -v COMPLETED "$JOBS/sacct.txt" | grep -q .; then
        cat "$JOBS/sacct.txt" >&2; show_failed "sacct reports jobs that did not complete"
    fi
else
    checked_by="scontrol show job (no accounting storage, so no sacct)"
    states=$(job_states "$jid"; job_states "$ejid")
    n_ok=$(grep -c '^COMPLETED 0:0$' <<<"$states" || true)
    [[ $n_ok -eq $((SHARDS + 1)) ]] || show_failed "job states: $(tr '\n' ',' <<<"$states")"
fi
for ((k = 0; k < SHARDS; k++)); do
    [[ $(cat "$JOBS/render_$k.rc" 2>/dev/null) == 0 ]] || show_failed "render task $k: no exit 0"
done
[[ $(cat "$JOBS/encode.rc") == 0 ]] || show_failed "encode exited $(cat "$JOBS/encode.rc")"
[[ -s $FARM/tour.mp4 ]] || show_failed "no $FARM/tour.mp4"
say "farm done: ${SHARDS} render tasks + encode completed (checked by $checked_by)"

# ---- 5. the same render as one process -------------------------------------------------------
say "rendering the same tour as one process"
t_single_start=$(now)
"$TOURGEN" render "$TOUR" --out "$SINGLE" --quiet --size "$SIZE"
t_single_rendered=$(now)
"$TOURGEN" encode "$SINGLE" --quiet
t_single_done=$(now)

# ---- 6. frame for frame ----------------------------------------------------------------------
find "$FARM/frames" -maxdepth 1 -type f -name 'frame_*.png' -printf '%f\n' | sort >"$SCRATCH/farm.list"
find "$SINGLE/frames" -maxdepth 1 -type f -name 'frame_*.png' -printf '%f\n' | sort >"$SCRATCH/single.list"
n_farm=$(wc -l <"$SCRATCH/farm.list")
n_single=$(wc -l <"$SCRATCH/single.list")
cmp -s "$SCRATCH/farm.list" "$SCRATCH/single.list" ||
    { diff "$SCRATCH/farm.list" "$SCRATCH/single.list" | head -n 20 >&2
      die "frame names differ: farm $n_farm frames, single $n_single"; }
(( n_farm > 0 )) || die "no frames rendered"
n_diff=0
while read -r f; do
    if ! cmp -s "$FARM/frames/$f" "$SINGLE/frames/$f"; then
        (( n_diff < 10 )) && say "differs: $f"
        n_diff=$((n_diff + 1))
    fi
done <"$SCRATCH/farm.list"
(( n_diff == 0 )) || die "$n_diff of $n_farm frames differ between the farm and the single run"

if cmp -s "$FARM/tour.mp4" "$SINGLE/tour.mp4"; then
    mp4="byte-identical"
elif command -v ffmpeg >/dev/null 2>&1; then
    ffmpeg -v error -i "$FARM/tour.mp4" -f framemd5 - | grep -v '^#' >"$SCRATCH/farm.md5"
    ffmpeg -v error -i "$SINGLE/tour.mp4" -f framemd5 - | grep -v '^#' >"$SCRATCH/single.md5"
    if cmp -s "$SCRATCH/farm.md5" "$SCRATCH/single.md5"; then
        mp4="bytes differ, decoded frames identical (ffmpeg framemd5)"
    else
        mp4="bytes differ AND decoded frames differ (ffmpeg framemd5)"
    fi
else
    mp4="bytes differ (no ffmpeg to compare the decoded frames)"
fi
if cmp -s "$FARM/frames.csv" "$SINGLE/frames.csv"; then csv="identical"; else csv="differ"; fi

# ---- 7. figures --------------------------------------------------------------------------------
sub() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a - b }'; }
slurm_elapsed() {   # StartTime..EndTime of job/task $1 from scontrol, whole seconds ("?" if gone)
    local line s e
    line=$(scontrol -o show job "$1" 2>/dev/null | head -n 1)
    s=$(sed -n 's/.* StartTime=\([^ ]*\).*/\1/p' <<<"$line")
    e=$(sed -n 's/.* EndTime=\([^ ]*\).*/\1/p' <<<"$line")
    if [[ -n $s && -n $e ]]; then echo $(( $(date -d "$e" +%s) - $(date -d "$s" +%s) )); else echo "?"; fi
}
# One line per job: name, start, end (the wrapped command's own clock), Slurm's elapsed.
{
    for ((k = 0; k < SHARDS; k++)); do
        echo "${jid}_$k $(cat "$JOBS/render_$k.start") $(cat "$JOBS/render_$k.end") $(slurm_elapsed "${jid}_$k")"
    done
    echo "$ejid(encode) $(cat "$JOBS/encode.start") $(cat "$JOBS/encode.end") $(slurm_elapsed "$ejid")"
} >"$JOBS/times.txt"
{
    echo
    echo "==== tourgen Slurm farm test: $(basename "$TOUR"), ${SIZE}, ${SHARDS} shards on $HOST ($CPUS CPUs)"
    printf '%-46s %8s s\n' "Slurm run, submit -> encode done:" "$(sub "$t_farm_done" "$t_submit")"
    printf '%-46s %8s s  (render %s s + encode %s s)\n' "single process, render + encode:" \
        "$(sub "$t_single_done" "$t_single_start")" \
        "$(sub "$t_single_rendered" "$t_single_start")" "$(sub "$t_single_done" "$t_single_rendered")"
    awk -v t0="$t_submit" '
        { name[NR] = $1; s[NR] = $2; e[NR] = $3; el[NR] = $4 }
        END {
            print "per job, in seconds (start = since the first sbatch; run = the wrapped command'"'"'s own"
            print "start..end; slurm = Slurm'"'"'s StartTime..EndTime, 1 s resolution; dispatch = start minus"
            print "the later of the submission and the last job end before it, i.e. the time Slurm took to"
            print "start the job once a CPU (or its dependency) was free):"
            printf "  %-14s %8s %8s %8s %9s\n", "job", "start", "run", "slurm", "dispatch"
            for (i = 1; i <= NR; i++) {
                ref = t0
                for (j = 1; j <= NR; j++) if (j != i && e[j] <= s[i] && e[j] > ref) ref = e[j]
                if (i < NR) { if (e[i] > last) last = e[i] } else gap = s[i] - last
                printf "  %-14s %8.2f %8.2f %8s %9.2f\n", name[i], s[i] - t0, e[i] - s[i], el[i], s[i] - ref
                if (i < NR) sum += s[i] - ref
            }
            printf "%-46s %8.2f s\n", "mean dispatch latency of the render tasks:", sum / (NR - 1)
            printf "%-46s %8.2f s\n", "gap, last shard end -> encode start:", gap
        }' "$JOBS/times.txt"
    printf '%-46s %s\n' "frames compared (frame_*.png, cmp):" "$n_farm, all byte-identical"
    printf '%-46s %s\n' "tour.mp4, farm vs single:" "$mp4"
    printf '%-46s %s\n' "frames.csv, farm vs single:" "$csv"
    printf '%-46s %s\n' "jobs checked by:" "$checked_by"
    echo "PASS"
} | tee "$SCRATCH/summary.txt"
