#!/usr/bin/env bash
# The main job: build, then natural frequencies, a rest-to-rest simulation, and a solve of the
# seed case (with an animation of the plan, deflection x50); run folders with plots go to
# results/yue2002-frm3/; then the input-shaping baselines against that plan; then the
# practitioner's problem (yue2002-frm3-settle: quiet after arrival on every payload of ±20 %,
# in the seed's 2.0 s) with its fair baselines and robustness study in results/yue2002-frm3-settle/.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh flexplan
fp=./build/flexplan
$fp modes yue2002-frm3 --count 6
$fp simulate yue2002-frm3 --to 2.0,0.9,0.1 --duration 2 --out results/yue2002-frm3/simulate
$fp solve yue2002-frm3 --out results/yue2002-frm3/solve --animate --scale 50
FLEXPLAN=$fp ./scripts/baselines-seed.sh
FLEXPLAN=$fp ./scripts/settle-study.sh
