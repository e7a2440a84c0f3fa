#!/usr/bin/env bash
# The beat network's training, small: three built-in demo songs (their beats are exact), a few steps of
# scripts/beat_network/train.py --check: the loss falls, and d2m's forward pass (whole song and frame by
# frame) equals torch's within 1e-4 on a stored input. Usage: beat_network_check.sh D2M SCRIPT_DIR
set -euo pipefail
d2m=$1
scripts=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/songs"
for bpm in 96 124 141; do "$d2m" demo-song -o "$work/songs/song$bpm.wav" --bpm "$bpm" --seed "$bpm" >/dev/null; done
/usr/bin/python3 "$scripts/beat_network/train.py" --d2m "$d2m" --train "$work/songs" --check "$work/check" --threads 1
