# The fallback's choice (issue #15), on the tuning set: never a reported month. The same weeks
# as tuning.yaml (Mon Feb 4 - Fri Feb 8 and Mon Aug 5 - Fri Aug 9 of Pittsburgh, Tucson and New
# York, 7 days of history before each), CLUE at its tuned e* = 1.0 and comfort margin 0.25,
# with the controller that takes over where the filter leaves nothing: the building's schedule
# (the default) or the schedule with occupied zones held inside the comfort band
# (agents.rule_based.BandedSchedule). The idea came from a diagnosis of a reported month
# (`python -m leaderboard.violations --city Pittsburgh --period jul`: CLUE's extra July
# violations are cold, at the start of occupancy, where the filter hands over to a schedule
# whose occupied heating setpoint, 21.1 °C, lies below the summer band's 23 °C); the choice is
# made here, by the tuning suite's rule fixed before the run (lowest mean occupied violation
# rate at mean energy at most 0.95x the schedule's; `python -m leaderboard.tuning --dir
# leaderboard/results/fallback`). Both settings run at the same revision. Run with
#   clue-gym leaderboard --suite leaderboard/suites/fallback.yaml --jobs 2
# Round 1 (the first entry and the schedule; 7 min here, 2 workers, revisions d6e490b and
# dd82812, the same code: the second only added results and README text): the
# banded fallback cut the mean occupied violation rate from 11.4 to 5.0 % at 0.956x the
# schedule's energy against 0.942x, over the rule's 0.95 cap, so the rule kept the schedule.
# Round 2, added after round 1 and run the same way: the banded fallback with a narrower
# planning margin (0.1 and 0 °C instead of 0.25), which saves energy; the same rule over all.
name: fallback
description: >
  CLUE's fallback controller on the tuning set: the building's schedule against the schedule
  held inside the comfort band while occupied, February and August working weeks of
  Pittsburgh, Tucson and New York, seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:5", "08-05:5"]
  seeds: [0]
entries:
  # Every clue entry states max_points 1344, D_B's bound when it ran (14 days; 28 since
  # tuning round 6, online_data.yaml), so that its records stay its results; in a week's episode
  # after 7 days of history D_B never reaches either bound.
  - agent: clue
    options: {e_star: 1.0, comfort_margin: 0.25, band_sample: false, temperature: 0.05, max_points: 1344}
    sweep: {fallback: [schedule, banded]}
  - agent: clue
    label: clue banded
    options: {e_star: 1.0, fallback: banded, band_sample: false, temperature: 0.05, max_points: 1344}
    sweep: {comfort_margin: [0.1, 0.0]}
  - agent: default-schedule
