#!/usr/bin/env bash
# Compares what the command-line tools write on every shipped scenario between two revisions:
# a refactor must leave every output byte for byte as it was (timings aside).
#
#   scripts/compare_outputs.sh BASE_REV              BASE_REV against the working tree
#   scripts/compare_outputs.sh BASE_REV OTHER_REV    two committed revisions
#
# Each side is built in Release (only flatquad-plan and flatquad-track, no tests): BASE_REV (and
# OTHER_REV) in a temporary git worktree, the working tree in build/compare. Then, for every
# scenarios/*.yaml that both sides have, each side runs
#
#   flatquad-plan  scenarios/S.yaml -o S/plan.csv --summary S/plan.json
#   flatquad-track scenarios/S.yaml --plan S/plan.json -o S/track        (tracking a saved plan)
#   flatquad-track scenarios/S.yaml -o S/track-in-process                (planning in-process)
#
# from a directory of the same layout, so the paths written into the outputs agree, and keeps
# stdout, stderr and the exit code of each command. Every file either side wrote is compared
# byte for byte after removing the timing fields: JSON keys ending in "seconds" and the "time"
# line of the plan report. A file only one side wrote is listed (new outputs are expected when
# a revision adds fields or files: the listing says which). Exit code 0 when everything both
# sides wrote is identical, 1 otherwise, 2 for bad usage.
#
#   scripts/compare_outputs.sh --tolerance REL BASE_REV [OTHER_REV]
#
# compares plans instead of bytes (for a change that moves how the planner gets to its optimum,
# not where it lands): each side builds flatquad-plan only and runs, for every scenario, just
#
#   flatquad-plan scenarios/S.yaml --summary S/plan.json
#
# then the two summaries must agree on the status and on the objective to REL relative
# (|a - b| <= REL max(|a|, |b|, 1e-12)); a table gives both objectives, the relative difference
# and both sides' total iterations and solves. Exit code 0 when every scenario agrees.
#
#   FLATQUAD_COMPARE_CACHE=DIR   keep the revision builds in DIR/<commit> and reuse them
#   FLATQUAD_COMPARE_KEEP=1      keep the outputs (the script prints where they are)
#   FLATQUAD_COMPARE_JOBS=N      build jobs (default 2)
set -euo pipefail

usage() {
  sed -n '2,35p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
tolerance=""
if [[ "${1:-}" == "--tolerance" ]]; then
  [[ $# -ge 2 ]] || usage
  tolerance=$2
  shift 2
  python3 -c "import sys; t = float(sys.argv[1]); sys.exit(0 if t >= 0 else 1)" "$tolerance" 2>/dev/null ||
    { echo "compare_outputs: --tolerance: expected a relative tolerance >= 0, got '$tolerance'" >&2; exit 2; }
fi
[[ $# -ge 1 && $# -le 2 && "$1" != -* ]] || usage

repo=$(git -C "$(dirname "$0")/.." rev-parse --show-toplevel)
cd "$repo"
base_rev=$(git rev-parse --verify "$1^{commit}") || { echo "compare_outputs: unknown revision '$1'" >&2; exit 2; }
other_rev=""
if [[ $# -eq 2 ]]; then
  other_rev=$(git rev-parse --verify "$2^{commit}") || { echo "compare_outputs: unknown revision '$2'" >&2; exit 2; }
fi
jobs=${FLATQUAD_COMPARE_JOBS:-2}

work=$(mktemp -d -t flatquad-compare.XXXXXX)
worktrees=()
cleanup() {
  for w in "${worktrees[@]}"; do git -C "$repo" worktree remove --force "$w" >/dev/null 2>&1 || true; done
  if [[ "${FLATQUAD_COMPARE_KEEP:-0}" == "1" ]]; then
    echo "compare_outputs: outputs kept in $work"
  else
    rm -rf "$work"
  fi
}
trap cleanup EXIT

configure_and_build() {  # source dir, build dir
  if [[ ! -f "$2/build.ninja" ]]; then
    cmake -S "$1" -B "$2" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLATQUAD_BUILD_TESTS=OFF \
      -DFLATQUAD_BUILD_EXAMPLES=OFF -DFLATQUAD_BUILD_BENCH=OFF -DFLATQUAD_INSTALL=OFF >"$2.configure.log" 2>&1 ||
      { cat "$2.configure.log" >&2; return 1; }
  fi
  local targets=(flatquad-plan flatquad-track)
  [[ -z "$tolerance" ]] || targets=(flatquad-plan)
  nice -n 10 cmake --build "$2" -j "$jobs" --target "${targets[@]}" >"$2.build.log" 2>&1 ||
    { tail -40 "$2.build.log" >&2; return 1; }
}

# Prints "source_dir build_dir" for a committed revision, building it when needed.
build_revision() {
  local rev=$1 root src
  if [[ -n "${FLATQUAD_COMPARE_CACHE:-}" ]]; then
    root="$FLATQUAD_COMPARE_CACHE/$rev"
  else
    root="$work/rev-$rev"
  fi
  src="$root/src"
  mkdir -p "$root"
  if [[ ! -d "$src" ]]; then
    git -C "$repo" worktree add --detach "$src" "$rev" >/dev/null 2>&1
  fi
  [[ -n "${FLATQUAD_COMPARE_CACHE:-}" ]] || worktrees+=("$src")
  echo "compare_outputs: building $(git -C "$repo" log -1 --format='%h %s' "$rev" | cut -c1-80)" >&2
  configure_and_build "$src" "$root/build" || return 1
  echo "$src $root/build"
}

# Runs every command of the header comment for one side: source dir, build dir, output dir.
run_side() {
  local src=$1 build=$2 out=$3 s name
  mkdir -p "$out"
  ln -s "$src/scenarios" "$out/scenarios"
  local plan="$build/src/cli/flatquad-plan" track="$build/src/cli/flatquad-track"
  for s in "${scenarios[@]}"; do
    name=$(basename "$s" .yaml)
    mkdir -p "$out/$name"
    if [[ -n "$tolerance" ]]; then
      (
        cd "$out"
        set +e
        "$plan" "scenarios/$name.yaml" --summary "$name/plan.json" >"$name/plan.stdout" 2>"$name/plan.stderr"
        echo $? >"$name/plan.exit"
      )
      continue
    fi
    (
      cd "$out"
      set +e
      "$plan" "scenarios/$name.yaml" -o "$name/plan.csv" --summary "$name/plan.json" \
        >"$name/plan.stdout" 2>"$name/plan.stderr"
      echo $? >"$name/plan.exit"
      if [[ -f "$name/plan.json" ]]; then
        "$track" "scenarios/$name.yaml" --plan "$name/plan.json" -o "$name/track" \
          >"$name/track.stdout" 2>"$name/track.stderr"
        echo $? >"$name/track.exit"
      fi
      "$track" "scenarios/$name.yaml" -o "$name/track-in-process" \
        >"$name/track-in-process.stdout" 2>"$name/track-in-process.stderr"
      echo $? >"$name/track-in-process.exit"
    )
  done
  rm "$out/scenarios"
}

# The file without its timing fields.
normalize() {
  python3 - "$1" <<'EOF'
import re, sys
text = open(sys.argv[1], encoding="utf-8", errors="surrogateescape").read()
text = re.sub(r'\n[ \t]*"[A-Za-z_]*seconds": *[-+0-9.eE]+,?(?=\n)', "", text)
text = re.sub(r'"[A-Za-z_]*seconds": *[-+0-9.eE]+, *', "", text)
text = re.sub(r'(?m)^  time +[0-9.]+ s solving, [0-9.]+ s setting up\n', "", text)
sys.stdout.write(text)
EOF
}

if [[ -n "$other_rev" ]]; then
  read -r head_src head_build < <(build_revision "$other_rev")
  head_label=$(git rev-parse --short "$other_rev")
else
  head_src=$repo
  head_build=$repo/build/compare
  echo "compare_outputs: building the working tree ($(git rev-parse --short HEAD) + changes)" >&2
  configure_and_build "$head_src" "$head_build"
  head_label="working tree"
fi
read -r base_src base_build < <(build_revision "$base_rev")
base_label=$(git rev-parse --short "$base_rev")

scenarios=()
for s in "$base_src"/scenarios/*.yaml; do
  name=$(basename "$s")
  if [[ -f "$head_src/scenarios/$name" ]]; then
    scenarios+=("$name")
    cmp -s "$s" "$head_src/scenarios/$name" || echo "note: scenarios/$name differs between the two sides"
  else
    echo "note: scenarios/$name exists only in $base_label"
  fi
done
for s in "$head_src"/scenarios/*.yaml; do
  [[ -f "$base_src/scenarios/$(basename "$s")" ]] || echo "note: scenarios/$(basename "$s") exists only in $head_label"
done

echo "compare_outputs: running ${#scenarios[@]} scenarios on $base_label" >&2
run_side "$base_src" "$base_build" "$work/base"
echo "compare_outputs: running ${#scenarios[@]} scenarios on $head_label" >&2
run_side "$head_src" "$head_build" "$work/head"

if [[ -n "$tolerance" ]]; then
  python3 - "$work" "$tolerance" "$base_label" "$head_label" "${scenarios[@]}" <<'EOF'
import json, os, sys
work, tol, base_label, head_label = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
names = [s[:-5] for s in sys.argv[5:]]
def load(side, name):
    try:
        with open(os.path.join(work, side, name, "plan.json"), encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None
bad = 0
print(f"| scenario | status | objective {base_label} | objective {head_label} | relative difference "
      f"| iterations (solves) {base_label} | iterations (solves) {head_label} |")
print("|---|---|---|---|---|---|---|")
for name in names:
    a, b = load("base", name), load("head", name)
    if a is None or b is None:
        where = "either side" if a is None and b is None else (base_label if a is None else head_label)
        print(f"| {name} | no summary from {where} | | | | | |")
        bad += 0 if a is None and b is None else 1
        continue
    fa, fb = a["objective"], b["objective"]
    rel = abs(fa - fb) / max(abs(fa), abs(fb), 1e-12)
    ok = a["status"] == b["status"] and rel <= tol
    bad += 0 if ok else 1
    status = a["status"] if a["status"] == b["status"] else f"{a['status']} / {b['status']}"
    count = lambda j: f"{j['solver']['total_iterations']} ({j['solver']['solves']})"
    print(f"| {name} | {status} | {fa:.10g} | {fb:.10g} | {rel:.2e}{'' if ok else ' DIFFERS'} "
          f"| {count(a)} | {count(b)} |")
print(f"compare_outputs: {base_label} vs {head_label}: {len(names) - bad} of {len(names)} "
      f"scenarios agree to {tol:g} relative")
sys.exit(1 if bad else 0)
EOF
  exit $?
fi

differ=0 same=0 only=0
while IFS= read -r f; do
  a="$work/base/$f" b="$work/head/$f"
  if [[ ! -e "$a" || ! -e "$b" ]]; then
    echo "only in $([[ -e "$a" ]] && echo "$base_label" || echo "$head_label"): $f"
    only=$((only + 1))
    continue
  fi
  if cmp -s <(normalize "$a") <(normalize "$b"); then
    same=$((same + 1))
  else
    differ=$((differ + 1))
    echo "DIFFERS: $f"
    diff -u --label "$base_label/$f" --label "$head_label/$f" <(normalize "$a") <(normalize "$b") |
      head -40 | cut -c1-200 || true
  fi
done < <(cd "$work" && { (cd base && find . -type f); (cd head && find . -type f); } | sed 's|^\./||' | sort -u)

echo "compare_outputs: $base_label vs $head_label: $same files identical (timings aside), $differ differ, $only written by one side only"
[[ $differ -eq 0 ]]
