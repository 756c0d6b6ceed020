# The tuning set of the planning agents' knobs (issue #15): never a reported month. The reported
# periods are January and July of Pittsburgh, Tucson and New York; these are a winter and a
# summer week of the same cities next to them (Mon Feb 4 - Sun Feb 10 and Mon Aug 5 - Sun Aug
# 11, 1991 calendar), with 7 days of history before each, as the paper suite.
#
# One knob at a time around CLUE's defaults (comfort margin 0.5 °C, e* = 0.5 °C), the rest at
# their defaults; the building's schedule is the reference. Run with
#   clue-gym leaderboard --suite tuning --jobs 2
# (about 40 minutes here); the committed results/tuning/leaderboard.md is its output. What
# was chosen from it, and why the other knobs keep the paper's values, is in the README
# ("Tuning: what was chosen on what").
name: tuning
description: >
  The tuning set: CLUE's comfort margin and e* swept one at a time on a February and an August
  week of Pittsburgh, Tucson and New York (never January or July), seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:7", "08-05:7"]
  seeds: [0]
entries:
  - agent: clue
  - agent: clue
    sweep: {comfort_margin: [0.0, 0.25, 0.8]}
  - agent: clue
    sweep: {e_star: [0.3, 1.0]}
  - agent: clue-static
  - agent: default-schedule
