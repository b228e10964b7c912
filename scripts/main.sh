#!/usr/bin/env bash
# The main job from a fresh clone: installs what is missing, builds the two tools, plans and tracks
# the paper's Simulation 1 and the two Simulation 2 cases (minimum time, minimum effort), draws the
# paper's Figures 5-15, a 3-D view and an overview sheet, and ends by printing where the figures
# and CSV files are and a table of the tracking metrics per controller.
#
#   scripts/main.sh            everything, outputs under out/
#   FLATQUAD_OUT=DIR ...       another output directory
#
# Exits non-zero as soon as a step fails (a plan that does not verify, a tracking run that fails,
# a figure that cannot be drawn), naming the step.
set -Eeuo pipefail  # -E: the ERR trap also fires inside functions
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

scripts/install-deps.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build/release -j "$jobs" --target flatquad-plan flatquad-track

bin=build/release/src/cli
out=${FLATQUAD_OUT:-out}
python=/usr/bin/python3  # Debian's, with python3-matplotlib (scripts/install-deps.sh)
step=""
trap 'echo "main.sh: FAILED: $step" >&2' ERR

# plan_and_track <scenario>: plan.csv, plan.json, track_<controller>.csv and summary.json in
# $out/<scenario>/ (the directory is emptied first, so nothing stale is left in it).
plan_and_track() {
  local scenario=$1 dir=$out/$1
  rm -rf "$dir"
  mkdir -p "$dir"
  step="planning $scenario (scenarios/$scenario.yaml)"
  echo "== $step"
  "$bin/flatquad-plan" "scenarios/$scenario.yaml" -o "$dir/plan.csv" --summary "$dir/plan.json"
  step="tracking $scenario with the planned reference"
  echo "== $step"
  "$bin/flatquad-track" "scenarios/$scenario.yaml" --plan "$dir/plan.json" -o "$dir"
}

plan_and_track paper-sim1
plan_and_track paper-sim2-min-time
plan_and_track paper-sim2-min-effort

step="drawing the figures"
echo "== $step"
"$python" scripts/plot_figures.py --sim1 "$out/paper-sim1" --min-time "$out/paper-sim2-min-time" \
  --min-effort "$out/paper-sim2-min-effort" -o "$out/figures" --quiet

step="printing the summary"
echo
echo "Figures (PNG and SVG) in $out/figures/:"
echo "  overview.png                      one sheet with the main panels"
echo "  fig05..fig10_*                    x, y, z and their velocities, desired vs FB, FF, RFB, RFF"
echo "  fig11_attitude, fig12_angular_rates"
echo "  fig13_path_xy                     the path, the obstacles as the constraints see them"
echo "  fig14_min_time, fig15_min_effort  Simulation 2"
echo "  fig16_path_3d                     3-D view"
echo "CSV and JSON:"
for scenario in paper-sim1 paper-sim2-min-time paper-sim2-min-effort; do
  echo "  $out/$scenario/: plan.csv, plan.json, track_{fb,ff,rfb,rff}.csv, summary.json"
done
echo
"$python" scripts/plot_figures.py --table "$out/paper-sim1" "$out/paper-sim2-min-time" \
  "$out/paper-sim2-min-effort"
echo
echo "What each number means and how it compares with the paper: docs/reproduction.md"
