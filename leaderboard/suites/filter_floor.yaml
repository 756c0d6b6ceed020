# Tuning round 8 (issue #15, "tuning discipline"): the confidence filter's accuracy floor, the
# `min_accuracy` of the "recall@accuracy" translation (agents/clue/threshold.py), which sets how
# much the filter hands to the banded fallback. It was chosen once, at 0.9, on held-out days of
# the histories before April and October (`python -m agents.clue.flag_bench`), for the flag's
# quality; never in closed loop. The idea comes from the reported Julys (read, not tuned on):
# there online CLUE falls back on about 30 % of steps and its static self on about 77 %, and
# the static one is the more comfortable in Pittsburgh's and New York's July. A lower floor
# flags more steps (the most uncertain ones first) and hands them to the banded rule.
# On the tuning set only: round 6's two-week episodes (Mon Feb 4 - Sun Feb 17 and Mon Aug 5 -
# Sun Aug 18 of Pittsburgh, Tucson and New York, 7 days of history before each; no January or
# July day in any episode or history), seed 0, online CLUE at every current default (e* 1.0,
# banded fallback, band sample, margin 0.4, η 0.02, D_B 28 days, daily re-fine-tune); the
# floor 0.9 (the current point) runs again at this revision beside 0.8 and 0.7, and the static
# CLUE at the current defaults beside them as a reference. The rule, fixed before the run, is
# the tuning suite's: the lowest mean occupied violation rate among the clue settings whose
# mean energy is at most 0.95x the schedule's (`python -m leaderboard.tuning --dir
# leaderboard/results/filter_floor`). Run with
#   clue-gym leaderboard --suite leaderboard/suites/filter_floor.yaml --jobs 2
# (36 jobs at revision 0f7b40a, 2026-12-22, one runner a core split by city: Pittsburgh 1533 s,
# Tucson 1575 s, New York 752 + 717 s). The rule chose 0.8 (1.6 % occupied violations at 0.938
# of the schedule's energy, against 1.8 % at 0.913 for 0.9; reward -161.6 against -151.6). The
# default stays 0.9: recall@accuracy lands on its floor, so 0.8 is a filter of accuracy 0.8,
# below the >= 0.9 issue #15 asks of it; 0.8 and 0.7 should not have been offered (README,
# "Tuning: what was chosen on what", round 8).
name: filter_floor
description: >
  The confidence filter's accuracy floor on the tuning set: online CLUE, two-week episodes of
  February and August in Pittsburgh, Tucson and New York, seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:14", "08-05:14"]
  seeds: [0]
entries:
  - agent: clue
    options: {e_star: 1.0, fallback: banded, band_sample: true, temperature: 0.02, comfort_margin: 0.4, max_points: 2688, refit_iterations: 50, translation: recall@accuracy}
    sweep: {min_accuracy: [0.9, 0.8, 0.7]}
  - agent: clue-static
    options: {e_star: 1.0, fallback: banded, band_sample: true, temperature: 0.02, comfort_margin: 0.4, translation: recall@accuracy, min_accuracy: 0.9}
  - agent: default-schedule
  - agent: banded-schedule
