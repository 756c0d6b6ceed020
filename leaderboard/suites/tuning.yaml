# The tuning set of the planning agents' knobs (issue #15): never a reported month. The reported
# periods are January and July of Pittsburgh, Tucson and New York; these are a winter and a
# summer working week of the same cities next to them (Mon Feb 4 - Fri Feb 8 and Mon Aug 5 -
# Fri Aug 9, 1991 calendar), with 7 days of history before each, as the paper suite.
#
# e* first (0.5 to 1.5, comfort margin 0.5 °C), then the comfort margin at e* = 1.0 (0.25,
# 0.8); the rest at their defaults; the building's schedule and the static CLUE as references.
# The rule, fixed before the run: the lowest mean occupied violation rate over the six weeks
# among the settings whose mean energy is at most 0.95x the schedule's
# (`python -m leaderboard.tuning` applies it to the results). Run with
#   clue-gym leaderboard --suite tuning --jobs 2
# (39 minutes here, 2 workers, 04:00-04:39 UTC 2026-12-18, at revision db77b03); the
# committed results/tuning/ are its output. The options were pinned after the run, when the
# defaults became its choice: job keys leave out options equal to the defaults, so the as-run
# file (git show db77b03:leaderboard/suites/tuning.yaml) wrote the e* = 0.5 and static jobs
# under other keys, and a rerun of this file runs those again. What was chosen, and why the
# other knobs keep their values, is in the README ("Tuning: what was chosen on what").
name: tuning
description: >
  The tuning set: CLUE's e* and comfort margin swept one at a time on a February and an August
  working week of Pittsburgh, Tucson and New York (never January or July), seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:5", "08-05:5"]
  seeds: [0]
entries:
  # Every option pinned, so the suite keeps its meaning when the defaults change (the defaults
  # are what it chose: e* = 1.0, comfort margin 0.25).
  # Every clue entry states max_points 1344, D_B's bound when it ran (14 days; 28 since
  # tuning round 6, online_data.yaml), so that its records stay its results; in a week's episode
  # after 7 days of history D_B never reaches either bound.
  - agent: clue
    options: {comfort_margin: 0.5, fallback: schedule, band_sample: false, temperature: 0.05, max_points: 1344}
    sweep: {e_star: [0.5, 0.8, 1.0, 1.5]}
  - agent: clue
    options: {e_star: 1.0, fallback: schedule, band_sample: false, temperature: 0.05, max_points: 1344}
    sweep: {comfort_margin: [0.25, 0.8]}
  - agent: clue-static
    options: {e_star: 0.5, comfort_margin: 0.5, fallback: schedule, band_sample: false, temperature: 0.05}
  - agent: default-schedule
