#!/usr/bin/env bash
# Installs what is missing and skips what is done: Debian packages, the venv
# with pinned PyPI packages, Fast Downward (built once per version, cached),
# and the catkin workspace build. Safe to run again; `make setup` calls it.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
CACHE=${FARMBOT_ROSPLAN_CACHE:-$HOME/.cache/farmbot_rosplan}
mkdir -p "$CACHE"
SETUP_T0=$(date +%s)
# each line says how long setup has run so far, so the slowest step shows (README, "Two commands")
log() { echo "[setup] $* (+$(( $(date +%s) - SETUP_T0 )) s)"; }

# 1. Debian packages (only the missing ones).
mapfile -t PKGS < <(grep -vE '^\s*(#|$)' "$REPO/tools/apt-packages.txt")
MISSING=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || MISSING+=("$p")
done
if [ ${#MISSING[@]} -gt 0 ]; then
  log "apt: installing ${MISSING[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${MISSING[@]}" >/dev/null
else
  log "apt: all ${#PKGS[@]} packages present"
fi

# 2. The venv, keyed by the requirements file so a change rebuilds it.
REQ_HASH=$(sha256sum "$REPO/requirements.txt" | cut -c1-12)
VENV="$CACHE/venv-$REQ_HASH"
if [ ! -f "$VENV/.complete" ]; then
  log "venv: creating $VENV"
  rm -rf "$VENV"
  /usr/bin/python3 -m venv --system-site-packages "$VENV"
  "$VENV/bin/pip" install -q --disable-pip-version-check -r "$REPO/requirements.txt" > "$CACHE/pip-install.log" 2>&1 \
    || { grep -v "is ignored: it is neither" "$CACHE/pip-install.log" | tail -30; exit 1; }
  touch "$VENV/.complete"
else
  log "venv: $VENV present"
fi
ln -sfn "$VENV" "$CACHE/venv"

# 3. Planners: Fast Downward from source (cached); FF, LAPKT, VAL and ENHSP came with the venv.
bash "$REPO/tools/build_fast_downward.sh" "$CACHE" "$VENV/bin/pip"
# ENHSP's jar needs Java 17 (default-jre-headless above); say so here rather than at the first plan.
if ! java -version 2>&1 | grep -qE 'version "(1[7-9]|[2-9][0-9])'; then
  log "java: ENHSP (planner enhsp) needs Java 17; found: $(java -version 2>&1 | head -1 || echo none)"
fi

# 4. The catkin workspace, outside the clone (see env.sh): src/farmbot_rosplan links to the repository.
#    --force-cmake: CMakeLists.txt globs msg/srv/action/rostest files, and a glob is only
#    re-read when cmake runs.
WS=${FARMBOT_ROSPLAN_WS:-$CACHE/ws/$(basename "$REPO")-$(printf '%s' "$REPO" | sha256sum | cut -c1-8)}
mkdir -p "$WS/src"
ln -sfn "$REPO" "$WS/src/farmbot_rosplan"
STAMP_SRC=$(cd "$REPO" && { cat package.xml CMakeLists.txt setup.py msg/* srv/* action/*; ls scripts test/rostest; } 2>/dev/null | sha256sum | cut -c1-12)
if [ ! -f "$WS/devel/setup.bash" ] || [ "$(cat "$WS/.build-stamp" 2>/dev/null)" != "$STAMP_SRC" ]; then
  log "catkin: building $WS"
  ( cd "$WS" && PATH="$VENV/bin:/usr/bin:$PATH" catkin_make --force-cmake -DPYTHON_EXECUTABLE=/usr/bin/python3 \
      -DCATKIN_ENABLE_TESTING=ON > "$WS/catkin_make.log" 2>&1 ) || { tail -40 "$WS/catkin_make.log"; exit 1; }
  echo "$STAMP_SRC" > "$WS/.build-stamp"
else
  log "catkin: $WS up to date"
fi
log "done. Use it in a shell with: source $REPO/tools/env.sh"
