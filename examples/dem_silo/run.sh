#!/usr/bin/env bash
# Regenerates the DEM reference data: the LAMMPS run (one core), the binning into silo_dem.nc,
# and the figure. Usage: bash run.sh [extra lmp -var NAME VALUE ...]
# Outputs of LAMMPS (field.txt ~20 MB, discharge*.txt, log.lammps) go to out/ (not committed).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here"
PY="${PYTHON:-$here/../../.venv/bin/python}"
mkdir -p out
start=$(date +%s)
OMP_NUM_THREADS=1 lmp -in in.silo -var OUT out -log out/log.lammps -screen none "$@"
mid=$(date +%s)
echo "LAMMPS: $((mid - start)) s wall"
"$PY" bin_to_netcdf.py out silo_dem.nc
"$PY" plot_dem.py silo_dem.nc dem_field.png
end=$(date +%s)
echo "total: $((end - start)) s wall"
