# Tuning round 5 (issue #15, "tuning discipline"): the planning band narrowed by κ times the
# model's predicted σ (`margin_sigmas`, agents/planning/reward.py), on top of the fixed 0.1 °C
# margin. The idea came from a diagnosis of Pittsburgh's July at η 0.02 (a reported month,
# read, not tuned on): CLUE's occupied violations are cold ones at 08:00 (18.8 % of that hour's
# occupied zone-steps) and 20:00 (14.5 %); its per-step log shows the plan at 08:00 leaving
# the heating off and predicting the zone to warm just past the band's edge on its own, and
# the zone ending a few tenths short. On the tuning set only: the weeks of tuning.yaml (Mon Feb 4 - Fri Feb 8 and Mon
# Aug 5 - Fri Aug 9 of Pittsburgh, Tucson and New York, 7 days of history before each), seed
# 0, online CLUE at its current settings (e* 1.0, banded fallback, margin 0.1, band sample,
# η 0.02); κ = 0 (the current point) runs again at this revision beside 1 and 2. The rule,
# fixed before the run, is the tuning suite's: the lowest mean occupied violation rate among
# the clue settings whose mean energy is at most 0.95x the schedule's (`python -m
# leaderboard.tuning --dir leaderboard/results/margin_sigma`). Run with
#   clue-gym leaderboard --suite leaderboard/suites/margin_sigma.yaml --jobs 2
# (30 jobs in 433 s, 2 workers, at revision 67c1719, 2026-12-18; predicted 9 min). The rule
# kept κ = 0: κ = 1 and 2 cut the violations to 3.0 and 2.1 % (from 4.1) but at 0.959 and
# 0.975 of the schedule's energy, over the 0.95 cap, and with a lower reward (-51.6, -52.5
# against -50.8).
name: margin_sigma
description: >
  The planning band's σ-scaled tightening on the tuning set: online CLUE, February and August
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
    options: {e_star: 1.0, fallback: banded, comfort_margin: 0.1, band_sample: true, temperature: 0.02, max_points: 1344}
    sweep: {margin_sigmas: [0.0, 1.0, 2.0]}
  - agent: default-schedule
  - agent: banded-schedule
