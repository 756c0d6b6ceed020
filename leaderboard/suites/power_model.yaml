# Tuning round 9 (issue #15, "tuning discipline"): the planning reward's power model.
# Every planning agent prices a setpoint's energy with a model fitted on the 7-day history's
# metered power. The effort model (the paper's proxy in watts, agents/planning/reward.py) sees
# no holding power; the deadband model adds the load of holding a zone at its setpoint. The
# idea came from the reported Julys (read, not tuned on: `python -m leaderboard.power_fit`, the
# README's "What the planner believes heating and cooling cost"). On the tuning weeks' own
# episodes (round 8's online CLUE at 0.9), fitted on each week's history, the deadband model
# explains more of the episode's power than the effort model in all six: R² 0.58-0.88 against
# -0.32-0.62 (`python -m leaderboard.power_fit --suite leaderboard/suites/filter_floor.yaml
# --city C --period 02-04:14 --labels "clue min_accuracy=0.9" --model deadband`, and
# `--model effort`); this round asks whether planning with it controls better.
# On the tuning set only: round 6's two-week episodes (Mon Feb 4 - Sun Feb 17 and Mon Aug 5 -
# Sun Aug 18 of Pittsburgh, Tucson and New York, 7 days of history before each; no January or
# July day in any episode or history), seed 0, online CLUE and CLUE static at every other
# current default (e* 1.0, banded fallback, band sample, margin 0.4, eta 0.02, D_B 28 days,
# daily re-fine-tune, accuracy floor 0.9); the effort model (the current point) runs again at
# this revision. The rule, fixed before the run, is the tuning suite's: the lowest mean occupied
# violation rate among the clue settings whose mean energy is at most 0.95x the schedule's
# (`python -m leaderboard.tuning --dir leaderboard/results/power_model`). Run with
#   clue-gym leaderboard --suite leaderboard/suites/power_model.yaml --jobs 2
# (36 jobs at revision d1fe2ca, 2026-12-22, one runner a core split by city: Pittsburgh 1187 s,
# Tucson 1203 s, New York 547 + 524 s). The rule kept the effort model: 1.8 % occupied
# violations at 0.913 of the schedule's energy, reward -151.6, against 2.1 % at 0.916 and
# -156.6 for the deadband model (README, "Tuning: what was chosen on what", round 9).
name: power_model
description: >
  The planning reward's power model on the tuning set: online CLUE and CLUE static, two-week
  episodes of February and August in Pittsburgh, Tucson and New York, seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:14", "08-05:14"]
  seeds: [0]
entries:
  - agent: clue
    options: {e_star: 1.0, fallback: banded, band_sample: true, temperature: 0.02, comfort_margin: 0.4, max_points: 2688, refit_iterations: 50, translation: recall@accuracy, min_accuracy: 0.9}
    sweep: {power_model: [effort, deadband]}
  - agent: clue-static
    options: {e_star: 1.0, fallback: banded, band_sample: true, temperature: 0.02, comfort_margin: 0.4, translation: recall@accuracy, min_accuracy: 0.9}
    sweep: {power_model: [effort, deadband]}
  - agent: default-schedule
  - agent: banded-schedule
