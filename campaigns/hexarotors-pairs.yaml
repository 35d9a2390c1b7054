# Two rotors fail together (at 2 s, hovering at 1 m) on the shipped hexarotors, every pair
# (issue 13). Each verdict is compared with Def. 6 of seed 000 and with the limit-aware
# prediction (docs/analyze-json.md "Authority"): adjacent pairs of beta-hex hover by Def. 6
# only below the rotors' minimum speed; star-hex keeps static hover after no pair loss.
name: hexarotors-pairs
airframes: [tilt-hex, star-hex, beta-hex, y-hex]
losses: pairs
seeds: [1]
wiring: sil
duration_s: 8
fault_at_s: 2
parallel: 2
