#!/usr/bin/env bash
# The main job from a fresh clone: installs what is missing, builds the two tools, plans and tracks
# the paper's Simulation 1 and the two Simulation 2 cases (minimum time, minimum effort) with the
# six controllers, and Simulation 1 once more after a hover in its disturbance, draws the
# paper's Figures 5-15, a 3-D view and an overview sheet, and ends by printing where the figures
# and CSV files are and a table of the tracking metrics per controller.
#
#   scripts/main.sh            everything, outputs under out/
#   FLATQUAD_OUT=DIR ...       another output directory
#   FLATQUAD_BIN=DIR ...       use the tools already built in DIR (no install, no build)
#
# Exits non-zero as soon as a step fails (a plan that does not verify, a tracking run that fails,
# a figure that cannot be drawn), naming the step.
set -Eeuo pipefail  # -E: the ERR trap also fires inside functions
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

if [[ -z "${FLATQUAD_BIN:-}" ]]; then
  scripts/install-deps.sh
  cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build build/release -j "$jobs" --target flatquad-plan flatquad-track
fi

bin=${FLATQUAD_BIN:-build/release/src/cli}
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
# Simulation 1 after a hover in the same disturbance (the same plan, reused)
step="tracking paper-sim1-hover (scenarios/paper-sim1-hover.yaml) with paper-sim1's plan"
echo "== $step"
rm -rf "$out/paper-sim1-hover"
"$bin/flatquad-track" scenarios/paper-sim1-hover.yaml --plan "$out/paper-sim1/plan.json" \
  -o "$out/paper-sim1-hover"
cp "$out/paper-sim1/plan.csv" "$out/paper-sim1/plan.json" "$out/paper-sim1-hover/"

# replanning in the loop (docs/replanning.md): a moving obstacle, and pop-up obstacles
for scenario in moving-obstacle pop-up-obstacles; do
  step="tracking $scenario (scenarios/$scenario.yaml) with replanning"
  echo "== $step"
  rm -rf "$out/$scenario"
  "$bin/flatquad-track" "scenarios/$scenario.yaml" -o "$out/$scenario"
done
step="drawing the replanning figures and the animated flight"
echo "== $step"
"$python" scripts/plot_replanning.py "$out/moving-obstacle" -o "$out/figures/moving-obstacle" \
  --gif --quiet
"$python" scripts/plot_replanning.py "$out/pop-up-obstacles" -o "$out/figures/pop-up-obstacles" \
  --quiet

step="drawing the figures"
echo "== $step"
"$python" scripts/plot_figures.py --sim1 "$out/paper-sim1" --min-time "$out/paper-sim2-min-time" \
  --min-effort "$out/paper-sim2-min-effort" -o "$out/figures" --quiet

step="printing the summary"
echo
echo "Figures (PNG and SVG) in $out/figures/:"
echo "  overview.png                      one sheet with the main panels"
echo "  fig05..fig10_*                    x, y, z and their velocities, desired vs the six controllers"
echo "  fig11_attitude, fig12_angular_rates"
echo "  fig13_path_xy                     the path, the obstacles as the constraints see them, each"
echo "                                    flown path's closest approach to an obstacle"
echo "  fig14_min_time, fig15_min_effort  Simulation 2"
echo "  fig16_path_3d                     3-D view"
echo "  moving-obstacle/, pop-up-obstacles/  replanning: replan_path_xy (obstacle tracks, replanned"
echo "                                    segments, flown paths), replan_latency; replan_flight.gif"
echo "CSV and JSON:"
for scenario in paper-sim1 paper-sim2-min-time paper-sim2-min-effort paper-sim1-hover; do
  echo "  $out/$scenario/: plan.csv, plan.json, track_{fb,ff,rfb,rff,fb_dob,ff_dob}.csv, summary.json"
done
for scenario in moving-obstacle pop-up-obstacles; do
  echo "  $out/$scenario/: track_*.csv, replans.csv, replan_obstacles.csv, replan_segments.csv, summary.json"
done
echo
"$python" scripts/plot_figures.py --table "$out/paper-sim1" "$out/paper-sim2-min-time" \
  "$out/paper-sim2-min-effort" "$out/paper-sim1-hover"
echo
echo "What each number means and how it compares with the paper: docs/reproduction.md"
