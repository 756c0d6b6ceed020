# Tuning round 7 (issue #15, "tuning discipline"): the planning band's fixed comfort margin
# again, at today's code. It was last chosen in round 3 (0.1 °C against 0.25, on working weeks,
# at η 0.05 and D_B 14 days), where 0.25 was the most comfortable setting and just over the
# rule's energy cap (0.952 against 0.95). Since then η 0.02 and the 28-day D_B have left room
# under the cap (0.889 of the schedule's energy in round 6), and on the reported months online
# CLUE still misses its static self in two Julys (the README's headline; read, not tuned on).
# On the tuning set only: round 6's two-week episodes (Mon Feb 4 - Sun Feb 17 and Mon Aug 5 -
# Sun Aug 18 of Pittsburgh, Tucson and New York, 7 days of history before each; no January or
# July day in any episode or history), seed 0, online CLUE at every current default (e* 1.0,
# banded fallback, band sample, η 0.02, D_B 28 days, daily re-fine-tune); margin 0.1 (the
# current point) runs again at this revision beside 0.25 and 0.4. The rule, fixed before the
# run, is the tuning suite's: the lowest mean occupied violation rate among the clue settings
# whose mean energy is at most 0.95x the schedule's (`python -m leaderboard.tuning --dir
# leaderboard/results/comfort_margin`). Run with
#   clue-gym leaderboard --suite leaderboard/suites/comfort_margin.yaml --jobs 2
# (30 jobs at revision 48e5132, 2026-12-22, one runner a core split by city, 1369-1781 s each,
# beside a CI run). The rule chose 0.4: 1.8 % occupied violations at 0.913 of the schedule's
# energy (largest 1.015, New York's February), against 2.2 % at 0.902 (0.25) and 3.4 % at
# 0.889 (0.1), at a lower reward (-151.6 against -149.2 and -147.2).
name: comfort_margin
description: >
  The planning band's comfort margin on the tuning set: online CLUE, two-week episodes of
  February and August in Pittsburgh, Tucson and New York, seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:14", "08-05:14"]
  seeds: [0]
entries:
  - agent: clue
    options: {e_star: 1.0, fallback: banded, band_sample: true, temperature: 0.02, max_points: 2688, refit_iterations: 50}
    sweep: {comfort_margin: [0.1, 0.25, 0.4]}
  - agent: default-schedule
  - agent: banded-schedule
