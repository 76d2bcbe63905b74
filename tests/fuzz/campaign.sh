#!/usr/bin/env bash
# Fuzz campaigns with the kit that tests/fuzz/make_kit.sh assembles in .gvfuzz/ (see
# docs/volume-file-format.md, "Fuzzing"): the five libFuzzer binaries (clang links libFuzzer, ASan
# and UBSan into them), the shared libraries they need besides the C and C++ runtimes (lib/), the
# kept corpus (corpus/) and this script. It needs no compiler and no network, only bash,
# coreutils, grep, sed, awk, tar and gzip, and finds everything relative to its own folder, so the
# kit runs from any copy of .gvfuzz and from any working directory.
#
#   campaign.sh run     --out DIR --time SECONDS [--execs N] [--workers W] [--targets "T ..."]
#   campaign.sh compare --out DIR --minutes M [--workers W]
#   campaign.sh rate    --out DIR [--seconds S] [--targets "T ..."]
#   campaign.sh check   --out DIR [--targets "T ..."]
#
# run      W independent workers per target, all targets at once (5 W processes: W = 3 fills 16
#          cores), each `-runs=ceil(N/W)` (N = --execs per target, default 10000000) and stopped
#          at the wall-time limit --time (the whole command, packing included, ends within it).
#          Each worker writes new inputs to its own folder and also reads the kept corpus (and
#          .gvfuzz/extra-corpus/<target>/ when present: unpack an earlier run's new_corpus.tar.gz
#          there to continue it). A worker that stops at a crash, leak, timeout or OOM is started
#          again for the runs it has left (at most --restarts times, default 10).
# compare  The brick_file target with its checksum-fixing mutator ("fix") and without it
#          ("plain": GV_FUZZ_NO_CHECKSUM_FIX=1 and -len_control=100, as before the mutator), W
#          workers each (default 2), both at once for M minutes; reports the cov / ft each worker
#          reached and those of the union of each side's inputs.
# rate     One worker per target, one target after the other, S seconds each (default 20):
#          executions per second, to size a campaign.
# check    Only the start-up check every mode begins with: each binary starts and replays its
#          corpus; leak detection is turned off if LeakSanitizer cannot run here (ptrace).
#
# Output (--out; at most 5 files, so that a machine that returns only a few files returns all):
#   summary.txt        settings, the per-target table (executions, exec/s, cov / ft, findings)
#   workers.tsv        one line per worker: executions, new units, cov, ft, findings, restarts
#   logs.tar.gz        every worker's libFuzzer log (<target>/w<N>/seg<K>.log) and stats file
#   artifacts.tar.gz   crash-*, leak-*, timeout-*, oom-*, slow-unit-* inputs (only when found)
#   new_corpus.tar.gz  run: per target (<target>/...), the new inputs a -merge=1 into the kept
#                      corpus kept; copy them into tests/fuzz/corpus/<target>/ or extra-corpus/
# The unpacked work folder (--work, default a fresh folder under ${TMPDIR:-/tmp}) is left in place.
#
# Sanitizer settings: UBSan reports stop the run (halt_on_error=1) so that they leave a crash
# input; --ubsan-recover only logs them. Stack traces are symbolized where llvm-symbolizer or
# addr2line is on PATH; else they give binary+offset: symbolize them with the same binaries
# (llvm-symbolizer --obj=.gvfuzz/bin/gv_fuzz_<target> 0xOFFSET).
set -u

KIT=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ALL_TARGETS="nifti nifti_gz nrrd brick_file transfer_function"
FUZZ_OPTS=(-timeout=10 -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1)

die() { echo "campaign.sh: $*" >&2; exit 2; }
now() { date +%s; }
usage() { sed -n '2,/^set -u/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }

MODE=${1:-}
[ -n "$MODE" ] || usage 2
shift
case $MODE in run|compare|rate|check) ;; -h|--help|help) usage 0 ;; *) die "unknown mode '$MODE' (run, compare, rate, check; --help)" ;; esac

OUTDIR="" TIME="" EXECS=10000000 WORKERS="" TARGETS=$ALL_TARGETS MINUTES="" SECONDS_EACH=20
RESERVE="" RESTARTS=10 WORK="" UBSAN_HALT=1
while [ $# -gt 0 ]; do
    case $1 in
    --out) OUTDIR=$2; shift 2 ;;
    --time) TIME=$2; shift 2 ;;
    --execs) EXECS=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --targets) TARGETS=$2; shift 2 ;;
    --minutes) MINUTES=$2; shift 2 ;;
    --seconds) SECONDS_EACH=$2; shift 2 ;;
    --reserve) RESERVE=$2; shift 2 ;;
    --restarts) RESTARTS=$2; shift 2 ;;
    --work) WORK=$2; shift 2 ;;
    --ubsan-recover) UBSAN_HALT=0; shift ;;
    -h|--help) usage 0 ;;
    *) die "unknown option '$1' (--help lists them)" ;;
    esac
done
isnum() { case $1 in '' | *[!0-9]*) return 1 ;; esac; }
posint() { isnum "$1" && [ "$1" -gt 0 ]; }
[ -n "$OUTDIR" ] || die "--out DIR is required (where the summary, logs and findings go)"
for t in $TARGETS; do
    case " $ALL_TARGETS " in *" $t "*) ;; *) die "unknown target '$t' (targets: $ALL_TARGETS)" ;; esac
done
case $MODE in
run)
    isnum "$TIME" || die "run needs --time SECONDS (the wall-time limit of the whole command)"
    posint "$EXECS" || die "--execs must be a positive number of executions per target"
    WORKERS=${WORKERS:-3}
    [ -n "$RESERVE" ] || { RESERVE=$((TIME / 10)); [ $RESERVE -lt 20 ] && RESERVE=20; [ $RESERVE -gt 60 ] && RESERVE=60; }
    isnum "$RESERVE" || die "--reserve must be seconds"
    [ "$TIME" -gt $((RESERVE + 30)) ] || die "--time $TIME leaves no fuzzing time after the ${RESERVE}s kept for the start-up check and packing"
    ;;
compare)
    posint "$MINUTES" || die "compare needs --minutes M"
    WORKERS=${WORKERS:-2}
    TARGETS=brick_file
    ;;
rate) posint "$SECONDS_EACH" || die "--seconds must be a positive number" ;;
esac
[ -z "$WORKERS" ] || posint "$WORKERS" || die "--workers must be a positive number"
isnum "$RESTARTS" || die "--restarts must be a number"

START=$(now)
mkdir -p "$OUTDIR" || die "cannot create $OUTDIR"
OUTDIR=$(cd "$OUTDIR" && pwd)
if [ -z "$WORK" ]; then WORK=$(mktemp -d "${TMPDIR:-/tmp}/gvfuzz-$MODE.XXXXXX") || die "cannot make a work folder"; fi
mkdir -p "$WORK" && WORK=$(cd "$WORK" && pwd)
EMPTY=$WORK/.empty
mkdir -p "$EMPTY"

# The environment the binaries run in: the kit's libraries; the checksum fix on unless a mode
# turns it off; findings of every sanitizer stop the run and leave their input.
unset GV_FUZZ_NO_CHECKSUM_FIX
LIBPATH=$KIT/lib
export LD_LIBRARY_PATH=$LIBPATH
DETECT_LEAKS=1
setenv() {
    export LD_LIBRARY_PATH=$LIBPATH
    export ASAN_OPTIONS="detect_leaks=$DETECT_LEAKS"
    export UBSAN_OPTIONS="halt_on_error=$UBSAN_HALT:print_stacktrace=1"
}
setenv
NOTES=()
note() { NOTES+=("$*"); echo "note: $*"; }

# If this script is interrupted, each running libFuzzer is stopped by its id (through its
# `timeout`, which passes SIGINT on: libFuzzer then prints its final stats and exits); the
# workers then write their stats and start nothing new.
PIDS=()
stop_children() {
    local f
    for f in "$WORK"/*/*/pid; do [ -f "$f" ] && kill -INT "$(cat "$f")" 2>/dev/null; done
}
trap 'echo "campaign.sh: interrupted; stopping the workers and writing what there is" >&2; INTERRUPTED=1; touch "$WORK/.stop"; stop_children' INT TERM
INTERRUPTED=0

# ---- start-up check: each binary starts and replays its kept corpus ---------------------------
declare -A BASE_COV BASE_FT
OK_TARGETS=""
check_targets() {
    local t bin log rc
    for t in $TARGETS; do
        bin=$KIT/bin/gv_fuzz_$t
        [ -x "$bin" ] || { note "$t: no binary $bin; skipped"; continue; }
        [ -d "$KIT/corpus/$t" ] || { note "$t: no corpus $KIT/corpus/$t; skipped"; continue; }
        log=$WORK/check-$t.log
        for _ in 1 2 3; do
            timeout -k 5 120 "$bin" -runs=0 "${FUZZ_OPTS[@]}" -detect_leaks=$DETECT_LEAKS "$EMPTY" "$KIT/corpus/$t" >"$log" 2>&1
            rc=$?
            [ $rc -eq 0 ] && break
            if grep -q "version .GLIBCXX\|version .CXXABI\|version .GCC_" "$log" && [ "$LIBPATH" = "$KIT/lib" ] && [ -d "$KIT/lib/compat" ]; then
                LIBPATH=$KIT/lib:$KIT/lib/compat; setenv
                note "the system's C++ runtime is older than the binaries': using the kit's lib/compat (libstdc++, libgcc_s)"
            elif grep -q "LeakSanitizer has encountered a fatal error\|LeakSanitizer does not work under ptrace" "$log" && [ $DETECT_LEAKS = 1 ]; then
                DETECT_LEAKS=0; setenv
                note "LeakSanitizer cannot run on this machine (it needs ptrace): leak detection is off"
            else
                break
            fi
        done
        if [ $rc -ne 0 ]; then
            note "$t: the start-up check failed (exit $rc; the log's end follows); skipped"
            tail -n 15 "$log" | sed 's/^/    /'
            grep -q "GLIBC_2\.[0-9]*' not found" "$log" && note "this machine's glibc is older than 2.34, which the binaries need"
            continue
        fi
        BASE_COV[$t]=$(sed -n 's/.*INITED.* cov: \([0-9]*\).*/\1/p' "$log" | tail -n 1)
        BASE_FT[$t]=$(sed -n 's/.*INITED.* ft: \([0-9]*\).*/\1/p' "$log" | tail -n 1)
        OK_TARGETS="$OK_TARGETS $t"
    done
    [ -n "$OK_TARGETS" ] || { echo "campaign.sh: no target passed the start-up check (logs in $WORK)" >&2; exit 1; }
    echo "start-up check passed:$OK_TARGETS (leak detection $([ $DETECT_LEAKS = 1 ] && echo on || echo off))"
}

# ---- one worker: libFuzzer runs (segments) until its executions are done or the deadline ------
# worker TARGET NAME RUNS DEADLINE [ENV=VALUE [FLAG]]: writes $WORK/TARGET/NAME/{new,artifacts,seg*.log,stats}.
worker() {
    local t=$1 name=$2 runs=$3 deadline=$4 extra_env=${5:-} extra_flags=()
    [ -n "${6:-}" ] && extra_flags=("$6")
    local dir=$WORK/$t/$name bin=$KIT/bin/gv_fuzz_$t
    local done_runs=0 seg=0 restarts=0 left need rc log ex nu cov ft best_cov=0 best_ft=0 new_total=0 last_rc=0
    local corpora=("$KIT/corpus/$t") began
    began=$(now)
    [ -d "$KIT/extra-corpus/$t" ] && corpora+=("$KIT/extra-corpus/$t")
    mkdir -p "$dir/new" "$dir/artifacts"
    [ -n "$extra_env" ] && export "${extra_env?}"
    trap 'touch "$WORK/.stop"' INT TERM
    while [ ! -f "$WORK/.stop" ]; do
        left=$((deadline - $(now)))
        [ $left -ge 5 ] || break
        need=$((runs - done_runs))
        [ $need -gt 0 ] || break
        seg=$((seg + 1))
        log=$dir/seg$seg.log
        timeout -s INT -k 10 $((left + 15)) "$bin" -runs=$need -max_total_time=$left "${FUZZ_OPTS[@]}" \
            -detect_leaks=$DETECT_LEAKS "${extra_flags[@]}" -artifact_prefix="$dir/artifacts/" "$dir/new" "${corpora[@]}" >"$log" 2>&1 &
        local fpid=$!
        echo $fpid >"$dir/pid"
        rc=0
        while kill -0 $fpid 2>/dev/null; do wait $fpid; rc=$?; done
        rm -f "$dir/pid"
        last_rc=$rc
        ex=$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
        nu=$(sed -n 's/^stat::new_units_added: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
        cov=$(grep ' cov: [0-9]' "$log" | tail -n 1 | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
        ft=$(grep ' ft: [0-9]' "$log" | tail -n 1 | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
        done_runs=$((done_runs + ${ex:-0}))
        new_total=$((new_total + ${nu:-0}))
        [ "${cov:-0}" -gt "$best_cov" ] && best_cov=${cov:-0}
        [ "${ft:-0}" -gt "$best_ft" ] && best_ft=${ft:-0}
        [ $rc -eq 0 ] && break
        [ -f "$WORK/.stop" ] && break
        [ $restarts -lt "$RESTARTS" ] || break
        restarts=$((restarts + 1))
    done
    local crash leak tmo oom slow
    crash=$(find "$dir/artifacts" -name 'crash-*' | wc -l)
    leak=$(find "$dir/artifacts" -name 'leak-*' | wc -l)
    tmo=$(find "$dir/artifacts" -name 'timeout-*' | wc -l)
    oom=$(find "$dir/artifacts" -name 'oom-*' | wc -l)
    slow=$(find "$dir/artifacts" -name 'slow-unit-*' | wc -l)
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "$name" "$done_runs" "$new_total" \
        "$(find "$dir/new" -type f | wc -l)" "$best_cov" "$best_ft" "$crash" "$leak" "$tmo" "$oom" "$slow" "$restarts" "$last_rc" \
        $(($(now) - began)) >"$dir/stats"
}

# Starts W workers of target T (names PREFIX1..PREFIXW) in the background.
start_workers() {
    local t=$1 w=$2 runs=$3 deadline=$4 prefix=$5 extra_env=${6:-} extra_flag=${7:-} i
    for i in $(seq 1 "$w"); do
        worker "$t" "$prefix$i" "$runs" "$deadline" "$extra_env" "$extra_flag" &
        PIDS+=($!)
    done
}

wait_workers() {
    local p
    for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null; done
    PIDS=()
}

# replay_cov T DIR...: cov and ft of all inputs in DIRs together (one -runs=0 replay), "cov ft".
replay_cov() {
    local t=$1 limit=$2 log
    shift 2
    log=$WORK/replay-$t-$RANDOM.log
    timeout -k 5 "$limit" "$KIT/bin/gv_fuzz_$t" -runs=0 "${FUZZ_OPTS[@]}" -detect_leaks=0 "$EMPTY" "$@" >"$log" 2>&1
    local c f
    c=$(sed -n 's/.*INITED.* cov: \([0-9]*\).*/\1/p' "$log" | tail -n 1)
    f=$(sed -n 's/.*INITED.* ft: \([0-9]*\).*/\1/p' "$log" | tail -n 1)
    echo "${c:--} ${f:--}"
}

# merge_target T LIMIT: merges T's new inputs (and extra-corpus/T) into a copy of the kept corpus
# within LIMIT seconds; the files the merge added go to $WORK/.newcorpus/T (if the merge does not
# finish, all the new inputs, unmerged); writes "NEW_FILES COV FT merged|unmerged" to
# $WORK/T/merge.result.
merge_target() {
    local t=$1 limit=$2 m=$WORK/$1/merged status=merged f d n u="- -" end left
    end=$(($(now) + limit))
    local extra=() dest=$WORK/.newcorpus/$1
    [ -d "$KIT/extra-corpus/$t" ] && extra+=("$KIT/extra-corpus/$t")
    rm -rf "$m" "$dest"
    mkdir -p "$m" "$WORK/$t/merge-artifacts" "$dest"
    cp "$KIT/corpus/$t"/* "$m/"
    if timeout -k 5 $((limit / 2)) "$KIT/bin/gv_fuzz_$t" -merge=1 "${FUZZ_OPTS[@]}" -detect_leaks=0 \
        -artifact_prefix="$WORK/$t/merge-artifacts/" "$m" "${extra[@]}" "$WORK/$t"/w*/new >"$WORK/merge-$t.log" 2>&1; then
        for f in "$m"/*; do [ -e "$KIT/corpus/$t/${f##*/}" ] || cp "$f" "$dest/"; done
        # Measured as the corpus was in the start-up check (a -runs=0 replay), so that the numbers
        # compare (the merge's own status line counts about 20 more edges and features).
        left=$((end - $(now)))
        [ $left -gt 1 ] && u=$(replay_cov "$t" $left "$m")
    else
        status=unmerged
        for d in "${extra[@]}" "$WORK/$t"/w*/new; do find "$d" -type f -exec cp {} "$dest/" +; done
    fi
    n=$(find "$dest" -type f | wc -l)
    echo "$n $u $status" >"$WORK/$t/merge.result"
}

# ---- packing: at most five files in --out --------------------------------------------------------
pack() {
    local stage=$WORK/.pack
    rm -rf "$stage"
    mkdir -p "$stage/logs" "$stage/artifacts"
    local d t n rel
    for d in "$WORK"/*/*/; do
        [ -f "$d/stats" ] || continue
        rel=${d#"$WORK"/}
        rel=${rel%/}
        mkdir -p "$stage/logs/$rel"
        cp "$d/stats" "$stage/logs/$rel/"
        for f in "$d"/seg*.log; do
            [ -f "$f" ] || continue
            # A log over 4 MB keeps its first and last 2 MB.
            if [ "$(stat -c %s "$f")" -gt 4000000 ]; then
                { head -c 2000000 "$f"; printf '\n[... %s: middle cut by campaign.sh ...]\n' "$(basename "$f")"; tail -c 2000000 "$f"; } >"$stage/logs/$rel/$(basename "$f")"
            else
                cp "$f" "$stage/logs/$rel/"
            fi
        done
        n=$(find "$d/artifacts" -type f 2>/dev/null | wc -l)
        if [ "$n" -gt 0 ]; then
            mkdir -p "$stage/artifacts/$rel"
            cp "$d"/artifacts/* "$stage/artifacts/$rel/"
            # The report that goes with each input: the segment logs that name it.
            for f in "$d"/artifacts/*; do grep -l "$(basename "$f")" "$d"/seg*.log 2>/dev/null | while read -r l; do
                cp "$l" "$stage/artifacts/$rel/$(basename "$f").$(basename "$l")"; done; done
        fi
    done
    cp "$WORK"/check-*.log "$stage/logs/" 2>/dev/null
    cp "$WORK"/merge-*.log "$stage/logs/" 2>/dev/null
    tar -czf "$OUTDIR/logs.tar.gz" -C "$stage" logs
    if [ -n "$(find "$stage/artifacts" -type f | head -n 1)" ]; then
        tar -czf "$OUTDIR/artifacts.tar.gz" -C "$stage" artifacts
    else
        rm -f "$OUTDIR/artifacts.tar.gz"
    fi
    if [ -d "$WORK/.newcorpus" ] && [ -n "$(find "$WORK/.newcorpus" -type f | head -n 1)" ]; then
        tar -czf "$OUTDIR/new_corpus.tar.gz" -C "$WORK/.newcorpus" .
        if [ "$(stat -c %s "$OUTDIR/new_corpus.tar.gz")" -gt 15000000 ]; then
            note "new_corpus.tar.gz is over 15 MB (more than a machine may return); it is kept in $WORK/.newcorpus only"
            rm -f "$OUTDIR/new_corpus.tar.gz"
        fi
    fi
}

write_workers_tsv() {
    { printf 'target\tworker\texecs\tnew_units_added\tnew_files\tcov\tft\tcrash\tleak\ttimeout\toom\tslow\trestarts\tlast_exit\tseconds\n'
      cat "$WORK"/*/*/stats 2>/dev/null; } >"$OUTDIR/workers.tsv"
}

settings() {
    echo "kit: $KIT ($(sed -n 's/^commit: //p' "$KIT/MANIFEST" 2>/dev/null))"
    echo "host: $(uname -srm), $(nproc) cores, $(date -u '+%Y-%m-%d %H:%M:%S UTC')"
    echo "libFuzzer options: ${FUZZ_OPTS[*]} -detect_leaks=$DETECT_LEAKS; UBSAN_OPTIONS=$UBSAN_OPTIONS; LD_LIBRARY_PATH=$LD_LIBRARY_PATH"
    echo "work folder: $WORK"
}

print_notes() { local n; for n in "${NOTES[@]}"; do echo "note: $n"; done; }

# ---- modes ----------------------------------------------------------------------------------------
check_targets

case $MODE in
check)
    { settings; echo
      printf '%-18s %8s %8s\n' target cov ft
      for t in $OK_TARGETS; do printf '%-18s %8s %8s\n' "$t" "${BASE_COV[$t]}" "${BASE_FT[$t]}"; done
      print_notes; } | tee "$OUTDIR/summary.txt"
    ;;

rate)
    for t in $OK_TARGETS; do
        [ $INTERRUPTED = 1 ] && break
        worker "$t" rate1 1000000000 $(($(now) + SECONDS_EACH))
    done
    write_workers_tsv
    pack
    { settings; echo
      echo "one worker per target, ${SECONDS_EACH}s each, one target at a time"
      printf '%-18s %10s %8s %8s %8s %6s\n' target execs exec/s cov ft crash
      for t in $OK_TARGETS; do
          s=$WORK/$t/rate1/stats
          [ -f "$s" ] || continue
          rate=$(sed -n 's/^stat::average_exec_per_sec: *\([0-9]*\).*/\1/p' "$WORK/$t/rate1"/seg*.log | tail -n 1)
          awk -F'\t' -v r="${rate:--}" '{printf "%-18s %10d %8s %8d %8d %6d\n", $1, $3, r, $6, $7, $8 + $9 + $10 + $11}' "$s"
      done
      print_notes; } | tee "$OUTDIR/summary.txt"
    ;;

run)
    FUZZ_END=$((START + TIME - RESERVE))
    RUNS=$(((EXECS + WORKERS - 1) / WORKERS))
    echo "run: targets$OK_TARGETS, $WORKERS workers each, $RUNS runs per worker ($EXECS per target), fuzzing until $(date -d "@$FUZZ_END" '+%H:%M:%S') (${RESERVE}s kept for merging and packing)"
    for t in $OK_TARGETS; do start_workers "$t" "$WORKERS" "$RUNS" "$FUZZ_END" w; done
    wait_workers
    FUZZ_SECONDS=$(($(now) - START))
    write_workers_tsv
    # Merge each target's new inputs into a copy of the kept corpus (all targets at once): the
    # files it adds are the run's contribution; a replay of the result gives the union coverage.
    declare -A UNION NEWKEPT
    left=$((START + TIME - 5 - $(now)))
    if [ $left -gt 5 ]; then
        for t in $OK_TARGETS; do
            merge_target "$t" "$left" &
            PIDS+=($!)
        done
        wait_workers
    else
        note "no time was left to merge the new inputs"
    fi
    for t in $OK_TARGETS; do
        r=$(cat "$WORK/$t/merge.result" 2>/dev/null)
        [ -n "$r" ] || r="- - - none"
        read -r nk uc uf st <<<"$r"
        NEWKEPT[$t]=$nk
        UNION[$t]="$uc $uf"
        case $st in
        unmerged) note "$t: the merge did not finish in time: new_corpus.tar.gz holds its workers' new inputs unmerged" ;;
        none) note "$t: not merged" ;;
        esac
    done
    pack
    { settings
      echo "mode run: $EXECS executions per target asked, $WORKERS workers per target, -runs=$RUNS each, wall-time limit ${TIME}s (fuzzing ended after ${FUZZ_SECONDS}s)"
      echo "cov / ft: the kept corpus's (start-up check) -> the best worker's last status line -> all the run's inputs together (replay after the merge)"
      echo
      printf '%-18s %3s %11s %8s %20s %22s %9s %6s %5s %5s %4s %4s\n' target W execs exec/s "cov corpus>best>all" "ft corpus>best>all" "new kept" crash leak tmout oom rest
      for t in $OK_TARGETS; do
          u=${UNION[$t]:-- -}
          awk -F'\t' -v t="$t" -v bc="${BASE_COV[$t]}" -v bf="${BASE_FT[$t]}" -v uc="${u% *}" -v uf="${u#* }" -v nk="${NEWKEPT[$t]:--}" '
              $1 == t { n++; ex += $3; if ($15 > 0) rate += $3 / $15; if ($6 > cov) cov = $6; if ($7 > ft) ft = $7; cr += $8; lk += $9; to += $10; om += $11; rs += $13 }
              END { printf "%-18s %3d %11d %8d %20s %22s %9s %6d %5d %5d %4d %4d\n", t, n, ex, rate,
                    bc ">" cov ">" uc, bf ">" ft ">" uf, nk, cr, lk, to, om, rs }' "$OUTDIR/workers.tsv"
      done
      echo
      echo "execs: stat::number_of_executed_units summed over workers and restarts; exec/s: the sum of the workers' rates;"
      echo "crash/leak/tmout/oom: artifact files (artifacts.tar.gz);"
      echo "new kept: inputs the merge added to the kept corpus (new_corpus.tar.gz); rest: restarts after a finding"
      print_notes; } | tee "$OUTDIR/summary.txt"
    ;;

compare)
    END=$((START + MINUTES * 60))
    echo "compare: brick_file with the checksum-fixing mutator (fix1..) and without it (plain1..), $WORKERS workers each, ${MINUTES} min"
    start_workers brick_file "$WORKERS" 2000000000 "$END" fix
    # A target with a custom mutator turns libFuzzer's -len_control off; plain turns it back on,
    # so that it fuzzes as the target did before it had the mutator.
    start_workers brick_file "$WORKERS" 2000000000 "$END" plain GV_FUZZ_NO_CHECKSUM_FIX=1 -len_control=100
    wait_workers
    write_workers_tsv
    UFIX=$(replay_cov brick_file 60 "$KIT/corpus/brick_file" "$WORK"/brick_file/fix*/new)
    UPLAIN=$(replay_cov brick_file 60 "$KIT/corpus/brick_file" "$WORK"/brick_file/plain*/new)
    pack
    { settings
      echo "mode compare: brick_file, $WORKERS workers per side, ${MINUTES} min, both sides at once; fix = custom mutator on, plain = GV_FUZZ_NO_CHECKSUM_FIX=1 -len_control=100"
      echo "kept corpus alone: cov ${BASE_COV[brick_file]} ft ${BASE_FT[brick_file]}"
      echo
      printf '%-8s %11s %8s %8s %8s %10s %6s\n' worker execs exec/s cov ft new_units finds
      awk -F'\t' '$1 == "brick_file" { printf "%-8s %11d %8d %8d %8d %10d %6d\n", $2, $3, ($15 > 0 ? $3 / $15 : 0), $6, $7, $4, $8 + $9 + $10 + $11 }' "$OUTDIR/workers.tsv"
      echo
      printf '%-6s %16s %16s\n' side "cov (all inputs)" "ft (all inputs)"
      printf '%-6s %16s %16s\n' fix "${UFIX% *}" "${UFIX#* }" plain "${UPLAIN% *}" "${UPLAIN#* }"
      echo "(all inputs: the kept corpus and every input the side's workers added, replayed together by one binary)"
      print_notes; } | tee "$OUTDIR/summary.txt"
    ;;
esac
echo "campaign.sh: results in $OUTDIR (work folder $WORK), $(($(now) - START))s"
