#!/bin/bash
# The preset's prior settings chosen again on the validation stream (PLAN.md).
# Run from the repository's root: bash docs/results/prior-validation-2026-12-24/run.sh [TASK...]
# Work goes to out/prior-validation (git ignores out/); the rollouts' JSON,
# without each episode's z, is copied beside this file as it is made.
# Every step is skipped when its output exists, so the script resumes.
set -euo pipefail
PACSTUDIO=${PACSTUDIO:-build/app/pacstudio}
HERE=docs/results/prior-validation-2026-12-24
WORK=out/prior-validation
TASKS=("$@"); [ ${#TASKS[@]} -gt 0 ] || TASKS=(push-easy grasp push-hard nav)

demos_args() {
  case $1 in
    grasp) echo "--envs 0:60 --per-env 5" ;;
    push-easy|push-hard) echo "--envs 0:150 --per-env 2" ;;
    nav) echo "--envs 0:100 --per-env 2" ;;
  esac
}
preset_args() {
  case $1 in
    grasp) echo "--epochs 350 --batch-size 32 --kl-weight 0.3 --kl-anneal 60 --seed 0" ;;
    push-easy|push-hard) echo "--epochs 20 --batch-size 16 --kl-weight 0.3 --kl-anneal 10 --seed 0" ;;
    nav) echo "--epochs 14 --batch-size 32 --kl-weight 0.5 --kl-anneal 5 --final-lr 0.1 --seed 0" ;;
  esac
}
candidates() {
  case $1 in
    grasp) echo "preset no-rotate lambda-0.2 lambda-0.5" ;;
    push-easy|push-hard) echo "preset lambda-0.1 lambda-1" ;;
    nav) echo "preset lambda-0.3 lambda-1 constant-lr" ;;
  esac
}
# a candidate's change replaces the preset's value of that option (or adds
# the flag), so no option is given twice
train_args() {
  local args=" $(preset_args "$1") " cand=$2
  case $cand in
    preset) ;;
    no-rotate) args="$args--no-rotate-augment " ;;
    lambda-*) args=$(echo "$args" | sed -E "s/ --kl-weight [^ ]+ / --kl-weight ${cand#lambda-} /") ;;
    constant-lr) args=$(echo "$args" | sed -E "s/ --final-lr [^ ]+ / --final-lr 1 /") ;;
  esac
  echo "$args"
}

for task in "${TASKS[@]}"; do
  mkdir -p "$WORK/$task" "$HERE/$task"
  demos="$WORK/$task/demos.hdf5"
  if [ ! -f "$WORK/$task/demos.ok" ]; then
    rm -f "$demos"
    "$PACSTUDIO" --gfx egl collect --task "$task" --expert $(demos_args "$task") --seed 0 --out "$demos"
    touch "$WORK/$task/demos.ok"
  fi
  for cand in $(candidates "$task"); do
    dir="$WORK/$task/$cand"
    if [ ! -f "$dir.trained" ]; then
      "$PACSTUDIO" train-prior --task "$task" --dataset "$demos" --out "$dir" \
        $(train_args "$task" "$cand") --json > "$dir.train.json"
      touch "$dir.trained"
    fi
    if [ ! -f "$HERE/$task/$cand.json" ]; then
      "$PACSTUDIO" --gfx egl rollout --task "$task" --policy prior --checkpoint "$dir" \
        --envs 0:1000 --seed 3 --json > "$dir.rollout.json"
      /usr/bin/python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
for e in d["per_episode"]:
    e.pop("z", None)
d["train"] = json.load(open(sys.argv[2]))
json.dump(d, open(sys.argv[3], "w"), indent=1)
' "$dir.rollout.json" "$dir.train.json" "$HERE/$task/$cand.json"
    fi
    echo "$task $cand: $(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["success_rate"])' "$HERE/$task/$cand.json")"
  done
done
/usr/bin/python3 "$HERE/summary.py" "$HERE"
