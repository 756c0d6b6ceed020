# The tuning set of the planning agents' knobs (issue #15): never a reported month. The reported
# periods are January and July of Pittsburgh, Tucson and New York; these are a winter and a
# summer week of the same cities next to them (Mon Feb 4 - Sun Feb 10 and Mon Aug 5 - Sun Aug
# 11, 1991 calendar), with 7 days of history before each, as the paper suite.
#
# e* first (0.5 to 1.5, comfort margin 0.5 °C), then the comfort margin at e* = 1.0 (0.25,
# 0.8); the rest at their defaults; the building's schedule and the static CLUE as references.
# The rule, fixed before the run: the lowest mean occupied violation rate over the six weeks
# among the settings whose mean energy is at most 0.95x the schedule's. Run with
#   clue-gym leaderboard --suite tuning --jobs 2
# (about 30 minutes here); the committed results/tuning/leaderboard.md is its output. What
# was chosen from it, and why the other knobs keep their values, is in the README
# ("Tuning: what was chosen on what").
name: tuning
description: >
  The tuning set: CLUE's e* and comfort margin swept one at a time on a February and an August
  working week of Pittsburgh, Tucson and New York (never January or July), seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:5", "08-05:5"]
  seeds: [0]
entries:
  - agent: clue
    sweep: {e_star: [0.5, 0.8, 1.0, 1.5]}
  - agent: clue
    options: {e_star: 1.0}
    sweep: {comfort_margin: [0.25, 0.8]}
  - agent: clue-static
  - agent: default-schedule
