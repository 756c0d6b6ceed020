# MPPI's own knobs (issue #15, "tuning discipline"): the temperature η of Eq. 13 and the
# perturbation's standard deviation, never chosen on data so far (0.05 and 1.5 °C since the
# planner was written). On the tuning set only: the weeks of tuning.yaml (Mon Feb 4 - Fri Feb 8
# and Mon Aug 5 - Fri Aug 9 of Pittsburgh, Tucson and New York, 7 days of history before each),
# seed 0, online CLUE at its current settings (e* 1.0, banded fallback, margin 0.1, the band
# sample), one knob at a time; the current point (η 0.05, σ 1.5) is the first sweep's middle
# value, so every setting runs at one revision. The idea came from a diagnosis of the August
# tuning week: at the first occupied step the executed heating setpoint sat at 17-21 °C, under
# the summer band's 23 °C that the band sample offered, which is what a weighted average over
# samples does when η is wide against the score differences. The rule, fixed before the run,
# is the tuning suite's: the lowest mean occupied violation rate among the clue settings whose
# mean energy is at most 0.95x the schedule's (`python -m leaderboard.tuning --dir
# leaderboard/results/mppi`). Every planning agent shares the chosen values. Run with
#   clue-gym leaderboard --suite leaderboard/suites/mppi.yaml --jobs 2
# (30 jobs; not run yet).
name: mppi
description: >
  MPPI's temperature and perturbation on the tuning set: online CLUE, February and August
  working weeks of Pittsburgh, Tucson and New York, seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:5", "08-05:5"]
  seeds: [0]
entries:
  # Every clue entry states max_points 1344, D_B's bound when it ran (14 days; 28 since
  # tuning round 6, online_data.yaml), so that its records stay its results; in a week's episode
  # after 7 days of history D_B never reaches either bound.
  - agent: clue
    options: {e_star: 1.0, fallback: banded, comfort_margin: 0.1, band_sample: true, noise_std: 1.5, max_points: 1344}
    sweep: {temperature: [0.02, 0.05, 0.1]}
  - agent: clue
    options: {e_star: 1.0, fallback: banded, comfort_margin: 0.1, band_sample: true, temperature: 0.05, max_points: 1344}
    sweep: {noise_std: [1.0, 2.0]}
  - agent: default-schedule
  - agent: banded-schedule
