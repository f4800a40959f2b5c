#!/usr/bin/env bash
# `make demo`: the main job on its embedded defaults. Solves the thesis's five
# scenarios with the default planner (LAMA on the cost domain, FF on the
# classical one) and prints each plan, its cost and VAL's verdict.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
cd "$REPO"
# shellcheck disable=SC1091
source tools/env.sh
for n in 1 2 3 4 5; do
  echo "=== thesis scenario $n (cost domain, lama, 5 s) ==="
  plan --planner lama --time-limit 5 pddl/domain-cost.pddl "pddl/problems/scenario$n-cost.pddl"
done
