#!/usr/bin/env bash
# Regenerate the small reference bag in bags/reference/ (used by tests/analysis and the docs):
# the full five-process stack in lockstep, active_toe, 3 strides, seed 1. Run from the repo root
# after `make build`; commit the result together with the commit it names.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck disable=SC1091
source tools/env.sh
out=$(mktemp -d)
exo-pantoe-run --scenario active_toe --strides 3 --seed 1 --out "$out" --no-analysis | tee "$out/run.txt"
bag=$(sed -n 's/^bag: //p' "$out/run.txt")
rm -rf bags/reference/active_toe_seed1
mkdir -p bags/reference
# A rosbag2 directory's file names follow its directory name.
mv "$bag" bags/reference/active_toe_seed1
mv bags/reference/active_toe_seed1/"$(basename "$bag")"_0.mcap bags/reference/active_toe_seed1/active_toe_seed1_0.mcap
sed -i "s/$(basename "$bag")_0.mcap/active_toe_seed1_0.mcap/" bags/reference/active_toe_seed1/metadata.yaml
commit=$(git rev-parse HEAD)
changed=$(git status --porcelain --untracked-files=no | awk '{print $2}' | tr '\n' ' ')
[ -z "$changed" ] || commit="$commit (plus uncommitted changes in: $changed)"
cat > bags/README.md <<EOT
# bags/

Runs write their bags here (\`exo-pantoe-run --out bags\`, the default); they are not committed.

## reference/active_toe_seed1

A small reference recording of the whole stack, for the analysis tests and the docs:

- command: \`exo-pantoe-run --scenario active_toe --strides 3 --seed 1 --no-analysis\`
  (regenerate with \`tools/make_reference_bag.sh\`)
- five node processes over DDS in lockstep at 1 kHz (sim backend, the shipped parameters)
- seed 1, speed 1.1 m/s, body mass 75 kg; 4 strides walked (the first is the detector's
  acquisition stride), 3 complete detected strides
- produced at commit \`$commit\`
- size: $(du -sh bags/reference/active_toe_seed1 | cut -f1)

\`exo-pantoe-energy bags/reference/active_toe_seed1\` prints its energy per stride and joint.
EOT
rm -rf "$out"
echo "reference bag: bags/reference/active_toe_seed1"
