# Tuning round 6 (issue #15, "tuning discipline": the D_B bound and the refit schedule, until now
# chosen a priori): online CLUE's data bound `max_points` (7, 14 and 28 days of 15-minute points
# a zone; 14 the current point) and its daily re-fine-tune (`refit_iterations` 50, the current
# point, against 0: the posterior still takes every transition, the kernel stays as fitted on
# the 7 days), with `clue-static` (fitted once) beside them as the reference the online model
# must beat. The bound only bites once D_B holds more than it, so the round runs two-week
# episodes, not the working weeks of rounds 1-5: Mon Feb 4 - Sun Feb 17 and Mon Aug 5 - Sun
# Aug 18 of Pittsburgh, Tucson and New York (7 days of history before each; no January or July
# day in any episode or history), seed 0, at the current settings of every other knob. The
# rule, fixed before the run, is the tuning suite's: the lowest mean occupied violation rate
# among the clue settings whose mean energy is at most 0.95x the schedule's (`python -m
# leaderboard.tuning --dir leaderboard/results/online_data`). Run with
#   clue-gym leaderboard --suite leaderboard/suites/online_data.yaml --jobs 2
name: online_data
description: >
  Online CLUE's D_B bound and daily re-fine-tune on the tuning set: two-week episodes of
  February and August in Pittsburgh, Tucson and New York, seed 0, clue-static beside them.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:14", "08-05:14"]
  seeds: [0]
entries:
  - agent: clue
    options: {e_star: 1.0, fallback: banded, comfort_margin: 0.1, band_sample: true, temperature: 0.02, refit_iterations: 50}
    sweep: {max_points: [672, 1344, 2688]}
  - agent: clue
    options: {e_star: 1.0, fallback: banded, comfort_margin: 0.1, band_sample: true, temperature: 0.02, max_points: 1344}
    sweep: {refit_iterations: [0]}
  - agent: clue-static
    options: {e_star: 1.0, fallback: banded, comfort_margin: 0.1, band_sample: true, temperature: 0.02}
  - agent: default-schedule
  - agent: banded-schedule
