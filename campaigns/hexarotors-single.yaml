# Seed 000 Table II in closed loop: every shipped hexarotor loses each of its rotors in
# turn (rotor 1 at 2 s, hovering at 1 m). The analysis predicts which recover static hover:
# tilt-hex, beta-hex, y-hex and fast-hex do; star-hex and alpha-hex (fully vulnerable) do not.
name: hexarotors-single
airframes: [tilt-hex, star-hex, alpha-hex, beta-hex, y-hex, fast-hex]
losses: single
seeds: [1]
wiring: sil
duration_s: 12
fault_at_s: 2
parallel: 2
