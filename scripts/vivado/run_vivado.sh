#!/usr/bin/env bash
# Vivado implementation of the RTL at the paper's 12 ns clock and a 5 ns stretch target.
# UNTESTED HERE: the project's machine has no Vivado. Usage (from anywhere):
#   bash scripts/vivado/run_vivado.sh [--top snn_axil_top] [--part xc7z035fbg767-1] [--out build/vivado] [--periods "12 5"]
# Each period gets its own folder build/vivado/<period>ns with utilization and timing reports.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
top="snn_axil_top"
part="xc7z035fbg767-1"
out="$repo/build/vivado"
periods="12 5"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --top) top="$2"; shift 2 ;;
    --part) part="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --periods) periods="$2"; shift 2 ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "run_vivado.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
if ! command -v vivado >/dev/null 2>&1; then
  echo "run_vivado.sh: 'vivado' is not on PATH. This flow needs AMD Vivado (2020.2 or later) with" >&2
  echo "Zynq-7000 device support; source <Vivado>/settings64.sh first. Nothing was run." >&2
  echo "Without Vivado, 'make synth' gives a Yosys resource estimate (no timing)." >&2
  exit 3
fi
if [[ ! -f "$repo/rtl/generated/snn_config.vh" ]]; then
  echo "run_vivado.sh: rtl/generated/snn_config.vh is missing: run 'make gen' first" >&2
  exit 2
fi
status=0
for p in $periods; do
  dir="$out/${p}ns"
  mkdir -p "$dir"
  echo "run_vivado.sh: $top on $part at $p ns -> $dir"
  if ! vivado -mode batch -nojournal -log "$dir/vivado.log" -source "$here/build.tcl" \
        -tclargs "$repo" "$dir" "$p" "$top" "$part"; then
    echo "run_vivado.sh: the $p ns run failed or missed timing (see $dir/vivado.log, $dir/timing_summary.rpt)" >&2
    status=1
  fi
done
exit $status
