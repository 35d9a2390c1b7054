# campaigns/hexarotors-pairs.yaml with the failed controller on the limit-respecting allocation
# (issue 13, core/limit_allocator.hpp, docs/analyze-json.md "Limit-aware allocation"): the same
# 60 pair losses, airframes that differ from the shipped ones only by `failsafe: {allocation:
# limits}`. Run from the repository root (the airframe paths are relative to it).
name: hexarotors-pairs-limits
airframes:
  - campaigns/airframes/tilt-hex-limits.yaml
  - campaigns/airframes/star-hex-limits.yaml
  - campaigns/airframes/beta-hex-limits.yaml
  - campaigns/airframes/y-hex-limits.yaml
losses: pairs
seeds: [1]
wiring: sil
duration_s: 8
fault_at_s: 2
parallel: 2
