"""Named SnnConfig presets of the closed loop (`make sim`, `python -m pymodel sim --preset NAME`).

SnnConfig's defaults stay the authors' constants (algorithm.md section 4). A preset overrides some
of them for the closed-loop chase; the chase's config, and so the RTL build of its replay
(verif/replay.py builds snn_top for the vector directory's own config), follow it.

`chase` (the default of `make sim`) was chosen on DEV seeds (100-104, never the report seed 0) with
`python -m pymodel diagnose` (pymodel/app/diagnose.py; docs/closed_loop.md has the commands and the
figures). What the measurements said:

- At 1 ms epochs the SNN's positions are background texture in >= 90 % of the epochs in 6 of 7
  scenarios: F (the predicted ego-flow) is 0.3-0.65 px per epoch, so every threshold is 1 event;
  the background gives 1 event (median) to 4-5 (99th percentile) per active line neuron, about 27 %
  of them spike in each orientation, and the prey's line neurons reach 1-4. Background layer-2
  spikes outnumber the prey's in every sampled epoch.
- gate_px_sq 900 (30 px): the authors' 122 px gate lets those background positions replace good
  CNN positions (fused 5-12 points below CNN-only on default, near-fast and urban DEV chases).
  30 px is the prey's largest image motion while a CNN result ages (33 ms frame period + 7.8 ms
  latency at up to about 760 px/s in near-fast), so a gated SNN position stays within the hit
  window of a correct CNN position. Open-loop, gates of 0-50 px were within 0.03 of each other.
- confirm_count 250 (the largest value): without a CNN lock the temporal filter confirms
  background SNN positions (layer 4 holds its output, so consecutive positions are "near"); the
  SNN_CONFIRMED epochs hit 0-12 % of the time. 250 leaves the SNN-only confirmation nearly off
  (weakly determined: with the 0.15 threshold the CNN lock rarely lapses; 6 vs 250 differed by
  < 0.001 open loop).
- Not changed: cnn_score_threshold. The detector's boxes at scores 0.15-0.4 are mostly false alarms
  (their precision is 0.07-0.47 per 0.05 bin, pooled over 12 DEV chases), and a 0.4 threshold
  raised the open-loop fused hit rate, but in the closed loop it left several chases (default,
  urban, forest) without any accepted box for seconds and the predator lost the prey: fused 0.00
  where 0.15 gave 0.48. `diagnose scores` prints the table again when new weights land. (With the
  track pursuit the closed loop lowers the fusion's threshold to the track's `gate_score`, 0.05,
  and holds this 0.15 itself for every box that is not the track's pick: target_track.fusion_box.)

`authors`: SnnConfig's defaults unchanged.
"""

from __future__ import annotations

from typing import Any

from pymodel.errors import InputError

PRESETS: dict[str, dict[str, Any]] = {
    "chase": {
        "gate_px_sq": 900,
        "confirm_count": 250,
    },
    "authors": {},
}
DEFAULT_PRESET = "chase"


def preset_overrides(name: str) -> tuple[tuple[str, Any], ...]:
    """The preset as ChaseSettings.snn_overrides (sorted (field, value) pairs)."""
    if name not in PRESETS:
        raise InputError("--preset", name, f"unknown closed-loop preset; choose one of {sorted(PRESETS)}")
    return tuple(sorted(PRESETS[name].items()))
