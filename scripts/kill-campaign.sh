#!/usr/bin/env bash
# The SIGKILL campaign of issue 12 ("crash safety, measured"): starts vidloc's long-running
# writers at tiny sizes, kills each with SIGKILL at seeded random moments, and checks
#
#   * that nothing left behind looks complete when it is not: every file under its final name is
#     byte-identical to the same file of an uninterrupted reference run (only temporary names —
#     `.tmp-*`, `*.tmp/`, `*.old/`, `<out>.tmp-*` — may hold partial content; append-only logs are
#     checked to be a prefix of the reference);
#   * for `vidloc train`, that `--resume` continues with at most one epoch lost (the epochs in
#     metrics.jsonl are those of the last checkpoint, or one more);
#   * that rerunning (resuming, for train) finishes with the same results as the uninterrupted run:
#     bit-identical datasets, forest models (but for the recorded training time), metrics and
#     network weights (model.bpk with burn's random parameter ids masked), demo tables.
#
# Usage: scripts/kill-campaign.sh [KILLS_PER_COMMAND] [SEED]   (defaults 20 and 1)
# Needs target/release/vidloc (`cargo build --release -p vidloc-cli`), jq and perl. Prints one
# line per command with the counts and exits 1 when any check failed. About two minutes.
set -u

KILLS=${1:-20}
SEED=${2:-1}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${VIDLOC:-$ROOT/target/release/vidloc}
[ -x "$BIN" ] || { echo "error: $BIN missing: cargo build --release -p vidloc-cli" >&2; exit 2; }
W=$(mktemp -d "${TMPDIR:-/tmp}/vidloc-kill-XXXXXX")
trap 'rm -rf "$W"' EXIT
# A copy, so that a rebuild during the campaign cannot swap binaries between a reference run and
# the runs compared with it.
V=$W/vidloc
cp "$BIN" "$V"
RANDOM=$SEED
FAILURES=0
cd "$W" || exit 2

fail() { echo "FAIL: $*"; FAILURES=$((FAILURES + 1)); }
now() { date +%s.%N; }
# A delay drawn uniformly in [0, $1) seconds from the seeded generator.
draw() { awk -v r=$(( (RANDOM << 15) | RANDOM )) -v t="$1" 'BEGIN { printf "%.3f", r / 1073741824 * t }'; }

# run_killed DELAY CMD...: start CMD, SIGKILL it after DELAY seconds; KILLED=1 when the kill
# ended it (exit status 137), 0 when it had finished already (RC holds its status).
run_killed() {
    local delay=$1
    shift
    "$@" >/dev/null 2>&1 &
    local pid=$!
    sleep "$delay"
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    RC=$?
    if [ $RC -eq 137 ]; then KILLED=1; else KILLED=0; fi
}

timed() { local t0; t0=$(now); "$@" >/dev/null 2>&1 || { echo "error: reference run failed: $*" >&2; exit 2; }; ELAPSED=$(awk -v a="$t0" -v b="$(now)" 'BEGIN { print b - a }'); }

# Temporary names: the only places partial content may be.
is_temporary() {
    case "/$1/" in
        */.tmp-* | *.tmp/* | *.old/* | *.tmp-*/* | *.old-*/*) return 0 ;;
    esac
    return 1
}

# Bytes that legitimately differ between two identical runs, masked: burn's random parameter ids
# in .bpk records (and so the .bpk digests in a checkpoint's checksums.json, and that manifest's
# own digest; the optimizer's record, keyed by those ids, is not compared at all, so neither is
# its size in checksums.json, which varies between runs), the training time in a forest model's
# header (format 2: bytes 76..84) and so the model's closing checksum (its last 16 bytes).
masked() {
    case "$1" in
        *.bpk) perl -0777 -pe 's/hparam_id\x1b.{8}/hparam_id\x1b\0\0\0\0\0\0\0\0/gs' "$1" ;;
        *.forest) perl -0777 -pe 'substr($_, 76, 8) = "\0" x 8; substr($_, -16) = "\0" x 16' "$1" ;;
        */checksums.json | checksums.json)
            jq -S 'del(.manifest) | .files |= with_entries(if (.key | endswith(".bpk")) then .value.digest = "" else . end)
                | if .files["optimizer.bpk"] then .files["optimizer.bpk"].bytes = 0 else . end' "$1" ;;
        *) cat "$1" ;;
    esac
}
same_file() { cmp -s <(masked "$1") <(masked "$2"); }
# The reproducible columns of metrics.jsonl (not the timings).
epochs_of() { [ -f "$1" ] && jq -c '[.epoch, .train_loss, .val_median_translation_m, .val_median_rotation_deg]' "$1"; }

# check_partial OUT REF: every final-named file in OUT is complete (identical to REF's), logs are
# prefixes of REF's. Files whose content depends on the wall clock are skipped: train.log, and
# the demo's report.md (its timing list); the frame caches are keyed by file modification times.
check_partial() {
    local out=$1 ref=$2 rel
    [ -e "$out" ] || return 0
    while IFS= read -r -d '' f; do
        rel=${f#"$out"/}
        is_temporary "$rel" && continue
        case "$rel" in
            train.log | */train.log | report.md | */.vidloc-cache/*) continue ;;
            optimizer.bpk | */optimizer.bpk) continue ;; # keyed by the random parameter ids
            # synth's output lock (`.<out>.lock`, flock-held): a kill cannot remove it, the next
            # run takes it and removes it; it must hold nothing.
            .*.lock | */.*.lock)
                [ -s "$f" ] && fail "$out/$rel: a lock file with content"
                continue ;;
        esac
        if [ ! -e "$ref/$rel" ]; then
            # Checkpoints of earlier epochs have no counterpart in the finished reference.
            case "$rel" in */checkpoints/* | checkpoints/*) continue ;; esac
            fail "$out/$rel: not in the reference run"
        elif [ "${rel##*/}" = metrics.jsonl ]; then
            local have
            have=$(epochs_of "$f" | wc -l)
            cmp -s <(epochs_of "$f") <(epochs_of "$ref/$rel" | head -n "$have") ||
                fail "$out/$rel: not a prefix of the reference's epochs"
        else
            case "$rel" in
                */checkpoints/* | checkpoints/*)
                    # A checkpoint of an earlier epoch differs from the final one; it must be a
                    # complete one of its epoch, which the resume checks below establish.
                    continue ;;
            esac
            same_file "$f" "$ref/$rel" || fail "$out/$rel: differs from the reference (incomplete?)"
        fi
    done < <(find "$out" -type f -print0)
}

# The files of a tree that a rerun must reproduce: not under temporary names (a killed run's
# staging directory `<out>.tmp-*` may stay behind), not the wall-clock logs.
final_files() {
    (cd "$1" && find . -type f | grep -v -e '/\.tmp-' -e '\.tmp-[^/]*/' -e '\.old-[^/]*/' -e '\.tmp/' -e '\.old/' \
        -e '/train\.log$' -e '/report\.md$' -e '/\.vidloc-cache/' -e '/optimizer\.bpk$' | sort)
}

# same_tree A B: identical files (masked) under identical names, temporary names ignored.
same_tree() {
    local a=$1 b=$2 rel
    local la lb
    la=$(final_files "$a")
    lb=$(final_files "$b")
    [ "$la" = "$lb" ] || { echo "  file lists differ: $(diff <(echo "$la") <(echo "$lb") | head -5 | tr '\n' ' ')"; return 1; }
    while IFS= read -r rel; do
        if [ "${rel##*/}" = metrics.jsonl ]; then
            cmp -s <(epochs_of "$a/$rel") <(epochs_of "$b/$rel") || { echo "  $rel differs"; return 1; }
        else
            same_file "$a/$rel" "$b/$rel" || { echo "  $rel differs"; return 1; }
        fi
    done <<<"$la"
}

report() { printf '%-14s kills %3d  reruns/resumes %3d  identical %3d/%d  finished-before-kill %d\n' "$1" "$2" "$3" "$4" "$5" "$6"; }

# ---------------------------------------------------------------------------------------------
# vidloc synth: the dataset directory appears only complete. Every start has --force over the
# complete output of the round before, so kills also land while an old scene is being replaced.
SYNTH=(nice -n 19 "$V" synth --scene room --sequences 3 --frames 200 --width 64 --height 48 --seed 5 --quiet)
mkdir -p ref out
timed "${SYNTH[@]}" --out ref/room
T=$ELAPSED
timed "${SYNTH[@]}" --out out/room # a forced rerun's time is what the kills are drawn over
T=$(awk -v a="$T" -v b="$ELAPSED" 'BEGIN { print (a < b ? a : b) }')
kills=0 reruns=0 same=0 early=0
while [ $kills -lt "$KILLS" ]; do
    run_killed "$(draw "$T")" "${SYNTH[@]}" --out out/room --force
    if [ $KILLED -eq 0 ]; then early=$((early + 1)); continue; fi
    kills=$((kills + 1))
    if [ -e out/room ]; then same_tree out/room ref/room || fail "synth: killed output out/room is incomplete"; fi
    "${SYNTH[@]}" --out out/room --force >/dev/null 2>&1 || fail "synth: rerun after a kill failed"
    reruns=$((reruns + 1))
    same_tree out/room ref/room && same=$((same + 1)) || fail "synth: rerun differs from the reference"
done
leftovers=$(find out -mindepth 1 -maxdepth 1 ! -name room | wc -l)
echo "  note: $leftovers temporary siblings of out/room (<out>.tmp-*, <out>.old-*) left by the kills"
report "synth" $kills $reruns $same $reruns $early

# ---------------------------------------------------------------------------------------------
# vidloc train (PoseNet and VidLoc, tiny): kill, resume, kill again ... until a resume finishes.
"$V" synth --scene room --sequences 3 --frames 60 --width 40 --height 30 --seed 5 --quiet --out data >/dev/null 2>&1
train_config() {
    cat >"$1.toml" <<EOF
seed = 7
[model]
kind = "$1"
hidden_size = 32
dropout = 0.1
[data]
path = "$W/data"
resize = 30
crop = [36, 27]
[clip]
length = 6
stride = 3
[train]
batch_size = 8
learning_rate = 2e-3
epochs = 6
alpha_rotation = 3.0
EOF
}
for kind in posenet vidloc; do
    train_config $kind
    TRAIN=(nice -n 19 "$V" train --config "$kind.toml" --quiet)
    rm -rf "run-$kind-ref" "run-$kind"
    timed "${TRAIN[@]}" --out "run-$kind-ref"
    T=$ELAPSED
    kills=0 resumes=0 same=0 chains=0 early=0 lost_ok=1
    fresh=1
    while [ $kills -lt "$KILLS" ] || [ $fresh -eq 0 ]; do
        args=(--out "run-$kind")
        [ $fresh -eq 1 ] || { args+=(--resume); resumes=$((resumes + 1)); }
        if [ $kills -ge "$KILLS" ]; then
            "${TRAIN[@]}" "${args[@]}" >/dev/null 2>"train.err"
            RC=$? KILLED=0
        else
            run_killed "$(draw "$T")" "${TRAIN[@]}" "${args[@]}"
        fi
        if [ $KILLED -eq 1 ]; then
            kills=$((kills + 1))
            fresh=0
            run="run-$kind"
            check_partial "$run" "run-$kind-ref"
            lines=$(epochs_of "$run/metrics.jsonl" 2>/dev/null | wc -l)
            done_epochs=$(jq -r .epochs_done "$run/checkpoints/last/state.json" 2>/dev/null ||
                jq -r .epochs_done "$run/checkpoints/last.old/state.json" 2>/dev/null || echo 0)
            [ $((lines - done_epochs)) -le 1 ] || { lost_ok=0; fail "train $kind: $lines epochs logged but the checkpoint holds $done_epochs"; }
            continue
        fi
        if [ $RC -ne 0 ]; then
            fail "train $kind: ${args[*]} exited $RC: $(tail -1 train.err 2>/dev/null)"
            rm -rf "run-$kind"
            fresh=1
            continue
        fi
        if [ $fresh -eq 1 ]; then early=$((early + 1)); rm -rf "run-$kind"; continue; fi
        chains=$((chains + 1))
        if same_tree "run-$kind" "run-$kind-ref"; then same=$((same + 1)); else fail "train $kind: resumed run differs from the uninterrupted one"; fi
        rm -rf "run-$kind"
        fresh=1
    done
    report "train $kind" $kills $resumes $same $chains $early
done

# ---------------------------------------------------------------------------------------------
# vidloc forest train: the model file appears only complete.
FOREST=(nice -n 19 "$V" forest train --data data --trees 3 --frames-per-tree 120 --pixels-per-frame 600 --depth 12 --seed 3)
timed "${FOREST[@]}" --out ref.forest
T=$ELAPSED
kills=0 reruns=0 same=0 early=0
while [ $kills -lt "$KILLS" ]; do
    rm -rf forest && mkdir forest
    run_killed "$(draw "$T")" "${FOREST[@]}" --out forest/model.forest
    if [ $KILLED -eq 0 ]; then early=$((early + 1)); continue; fi
    kills=$((kills + 1))
    if [ -e forest/model.forest ]; then same_file forest/model.forest ref.forest || fail "forest: killed run left an incomplete model"; fi
    "${FOREST[@]}" --out forest/model.forest >/dev/null 2>&1 || fail "forest: rerun failed"
    reruns=$((reruns + 1))
    same_file forest/model.forest ref.forest && same=$((same + 1)) || fail "forest: rerun differs"
done
report "forest train" $kills $reruns $same $reruns $early

# ---------------------------------------------------------------------------------------------
# vidloc eval: every artefact appears only complete; a rerun into the same directory matches.
EVAL=(nice -n 19 "$V" eval --run "run-posenet-ref" --run "run-vidloc-ref" --data data --mc-samples 4)
timed "${EVAL[@]}" --out eval-ref
T=$ELAPSED
kills=0 reruns=0 same=0 early=0
while [ $kills -lt "$KILLS" ]; do
    rm -rf eval
    run_killed "$(draw "$T")" "${EVAL[@]}" --out eval
    if [ $KILLED -eq 0 ]; then early=$((early + 1)); continue; fi
    kills=$((kills + 1))
    check_partial eval eval-ref
    "${EVAL[@]}" --out eval >/dev/null 2>&1 || fail "eval: rerun failed"
    reruns=$((reruns + 1))
    same_tree eval eval-ref && same=$((same + 1)) || fail "eval: rerun differs"
done
report "eval" $kills $reruns $same $reruns $early

# ---------------------------------------------------------------------------------------------
# vidloc demo on a tiny plan: rerunning into the killed output directory gives the same results.
sed -e 's/^frames = 60/frames = 30/' -e 's/^width = 64/width = 40/' -e 's/^height = 48/height = 30/' \
    -e 's/^resize = 48/resize = 30/' -e 's/^crop = \[64, 48\]/crop = [36, 27]/' -e 's/_epochs = 2/_epochs = 1/' \
    -e 's/^study_windows = \[1, .*/study_windows = [1, 5]/' -e 's/^windows = \[10, 20\]/windows = [5, 10]/' \
    -e 's/^length = 10/length = 5/' "$ROOT/configs/demo/quick.toml" >plan.toml
DEMO=(nice -n 19 "$V" demo --plan plan.toml --scenes room --out demo)
timed "${DEMO[@]}"
T=$ELAPSED
mv demo demo-ref
kills=0 reruns=0 same=0 early=0
while [ $kills -lt "$KILLS" ]; do
    rm -rf demo
    run_killed "$(draw "$T")" "${DEMO[@]}"
    if [ $KILLED -eq 0 ]; then early=$((early + 1)); continue; fi
    kills=$((kills + 1))
    check_partial demo demo-ref
    "${DEMO[@]}" >/dev/null 2>&1 || fail "demo: rerun after a kill failed"
    reruns=$((reruns + 1))
    same_tree demo demo-ref && same=$((same + 1)) || fail "demo: rerun differs"
done
report "demo" $kills $reruns $same $reruns $early

echo "failures: $FAILURES"
[ $FAILURES -eq 0 ]
