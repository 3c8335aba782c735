#!/bin/sh
# The Debian packages the tests need beside Python's (the README's test command runs
# this first): chromium and chromium-driver, for the browser test of the recorded
# Meshcat page (tests/meshcat_browser.py); slurmctld, slurmd, slurm-client and munge,
# for the studies on a single-node Slurm (tests/single_node_slurm.py). Installs the
# missing ones with apt-get, as root or through sudo; where it cannot, one line says
# what to install, and exit 1.
set -eu
missing=""
have() { command -v "$1" >/dev/null 2>&1 || [ -x "/usr/bin/$1" ] || [ -x "/usr/sbin/$1" ]; }
have chromium || missing="$missing chromium"
have chromedriver || missing="$missing chromium-driver"
have slurmctld || missing="$missing slurmctld"
have slurmd || missing="$missing slurmd"
have sbatch || missing="$missing slurm-client"
have munged || missing="$missing munge"
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ]; then
  sudo=""
elif command -v sudo >/dev/null 2>&1; then
  sudo="sudo"
else
  sudo="none"
fi
if [ "$sudo" = none ] || ! command -v apt-get >/dev/null 2>&1; then
  echo "scripts/install_test_packages.sh: the Debian packages${missing} are missing and" \
       "cannot be installed here (no apt-get, or neither root nor sudo): install them" \
       "(apt-get install -y${missing}), then run the tests again" >&2
  exit 1
fi
echo "[setup] installing${missing} (Debian), for the browser and Slurm tests"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq $missing >/dev/null
