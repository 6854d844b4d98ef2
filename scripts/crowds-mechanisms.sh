#!/usr/bin/env bash
# The mechanisms' study of docs/crowds.md ("The mechanisms' study, stated before its runs"):
#
#   scripts/crowds-mechanisms.sh configs OUT               OUT/cfg-{0.1,0.05,oracle}/VARIANT.toml
#   scripts/crowds-mechanisms.sh tune|report OUT VARIANT...   OUT/{tune,report}/{paper,replay}-VARIANT-PEDESTRIANS
#   scripts/crowds-mechanisms.sh full OUT VARIANT          OUT/full-VARIANT/ (the full report protocol)
#   python3 scripts/crowds-tables.py --mechanisms OUT      the page's tables and figure
#
# Run from the repository root after `cargo build --release -p safety-filter -p ethucy`. A
# variant names its mechanisms: P passive safety, C calibrated uncertainty, M hypotheses, R the
# planner's predicted clearance; `best` is none of them. The environment reduces a run (CI):
# BIN (the binaries' folder), SEEDS, LEVELS, DATA (recordings), WINDOWS; FULL (the parts of
# `full` to run: oracle, cv-0.05, cv-0.1, replay).
set -euo pipefail
BIN=${BIN:-target/release} SEEDS=${SEEDS:-100} LEVELS=${LEVELS:-easy,medium,hard} WINDOWS=${WINDOWS:-100}
DATA=${DATA:-data/ethucy/biwi_eth.txt data/ethucy/biwi_hotel.txt data/ethucy/crowds_zara01.txt data/ethucy/crowds_zara02.txt}
C=examples/social-nav/configs/crowds M='pgif+adaptive+uncertainty+core'
VARIANTS="best P C M R PCMR CMR PMR PCR PCM"  # configs for all ten; PMR and PCR were not run
# R: fixed before the tuning runs from the passive stage's geometry (docs/crowds.md).
REACH='
# R: the planner keeps out of the passive-safety stage'"'"'s sets (docs/crowds.md): clearance from
# every predicted position over the first second, at the stage'"'"'s one-step radius plus the
# collision distance (0.55 + 3 x 0.1 + 4.4 x 0.1 m).
[[methods.costs]]
kind = "predicted_clearance"
weight = 1e6
radius = 1.29
points = 10
'

# variant_config VARIANT PERCEPTION (0.1, 0.05 or oracle): the config on stdout.
variant_config() {
    local v=$1 s=$2 text
    if [ "$s" = oracle ]; then # exact predictions: perception's mechanisms (C, M) do not apply
        text=$(cat "$C/study-oracle.toml")
    else
        case $v in *C*) text=$(cat "$C/calibrated-cv-$s.toml") ;; *) text=$(cat "$C/study-cv-$s.toml") ;; esac
        case $v in *M*) text=${text/"predictor = { kind = \"constant_velocity\", window = 10 }"/$(grep '^predictor = ' "$C/modes-cv-0.1.toml")} ;; esac
    fi
    case $v in *R*) # the term goes with the method's costs, before [perception]
        if [[ $text == *$'\n[perception]'* ]]; then text=${text/$'\n[perception]'/"$REACH"$'\n[perception]'}
        else text="$text$REACH"; fi ;;
    esac
    printf '%s\n' "$text"
    case $v in *P*) printf '\n[passive_safety]\nenabled = true\n' ;; esac
}


# paper OUT VARIANT PERCEPTION PEDESTRIANS FIRST_SEED NOISE_SEEDS FOLDER
paper() {
    local extra=(); case $2 in *M*) extra=(--set max_pedestrians=24) ;; esac
    "$BIN/safety-filter" --config "$1/cfg-$3/$2.toml" --methods "$M" --first-seed "$5" --seeds "$SEEDS" --levels "$LEVELS" \
        --noise-seeds "$6" --no-figures --pedestrians "$4" "${extra[@]}" --out "$7" >/dev/null
}

# replay OUT VARIANT PEDESTRIANS SPLIT FOLDER
replay() {
    local extra=(); case $2 in *M*) extra=(--hypotheses --filter-config "$1/filter-24.toml") ;; esac
    # shellcheck disable=SC2086 # DATA is a list of files
    "$BIN/ethucy" --replay --data $DATA --windows "$WINDOWS" --split "$4" --config "$1/cfg-0.1/$2.toml" \
        --methods "$M@$2" --filter "${extra[@]}" --pedestrians "$3" --out "$5" >/dev/null
}

cmd=${1:?usage: see the header of this script}; out=${2:?usage: see the header of this script}; shift 2
case $cmd in
configs)
    for s in 0.1 0.05 oracle; do
        mkdir -p "$out/cfg-$s"
        for v in $VARIANTS; do variant_config "$v" "$s" >"$out/cfg-$s/$v.toml"; done
    done
    "$BIN/safety-filter" --print-filter-config | sed 's/^max_pedestrians = .*/max_pedestrians = 24/' >"$out/filter-24.toml"
    ;;
tune | report)
    [ "$cmd" = tune ] && { first=100; split=tuning; } || { first=0; split=report; }
    for v in "$@"; do
        for p in scripted reactive; do
            paper "$out" "$v" 0.1 "$p" "$first" 1 "$out/$cmd/paper-$v-$p"
            replay "$out" "$v" "$p" "$split" "$out/$cmd/replay-$v-$p"
        done
        echo "$v $cmd done $(date +%T)"
    done
    ;;
full)
    # FULL: the parts to run (all by default); a part whose folder is complete is kept.
    v=${1:?full needs a variant}; f="$out/full-$v"; parts=${FULL:-oracle cv-0.05 cv-0.1 replay}
    has() { [[ " $parts " == *" $1 "* ]] && [ ! -e "$2" ]; }
    if has oracle "$f/paper-oracle-scripted/summary.json"; then paper "$out" "$v" oracle scripted 0 5 "$f/paper-oracle-scripted"; fi
    for s in 0.05 0.1; do for p in scripted reactive; do
        if has "cv-$s" "$f/paper-cv-$s-$p/summary.json"; then paper "$out" "$v" "$s" "$p" 0 5 "$f/paper-cv-$s-$p"; fi
    done; done
    for p in scripted reactive; do
        if has replay "$f/replay-$p/replay_summary.json"; then replay "$out" "$v" "$p" report "$f/replay-$p"; fi
    done
    echo "$v full done $(date +%T)"
    ;;
*) echo "unknown command $cmd: configs, tune, report or full" >&2; exit 2 ;;
esac
