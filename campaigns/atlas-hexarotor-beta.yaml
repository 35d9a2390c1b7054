# A robustness atlas (docs/drills.md "Robustness atlas"): with --family and --sweep the
# airframes are the members of a generator sweep, e.g. the beta of seed 000's hexarotor
# family (eqs. 31-33, Table II: beta = 0 is fully vulnerable, any other beta robust):
#   hil campaign campaigns/atlas-hexarotor-beta.yaml --family hexarotor --sweep beta=-60:60:5 --in-process
# 25 members x 6 single rotor losses x 14 seeds = 2100 drills; campaign.html plots the
# recovered fraction against beta beside the analysis' prediction.
name: atlas-hexarotor-beta
airframes: [tilt-hex]
losses: single
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14]
wiring: sil
duration_s: 12
fault_at_s: 2
parallel: 2
