# The band sample of the MPPI planner (issue #15; agents/planning/mppi.py, "The band sample"),
# on the tuning set: never a reported month. The same weeks as tuning.yaml and fallback.yaml
# (Mon Feb 4 - Fri Feb 8 and Mon Aug 5 - Fri Aug 9 of Pittsburgh, Tucson and New York, 7 days
# of history before each), seed 0. The idea came from a diagnosis of the August week of
# Pittsburgh (a tuning week): most of online CLUE's occupied violations were cold ones at
# 20:00-20:45 that the model itself predicted, the nominal heating setpoint having drifted to
# 16-18 °C through the afternoon, out of the samples' reach. Online CLUE and the static one,
# with and without the band sample, at the current margin (0.1) and fallback (banded); online
# CLUE with the band sample at margin 0.25 as well, since a held band is cheaper to hold with a
# wider margin than a random sample. The rule, fixed before the run, as the tuning suite's:
# the lowest mean occupied violation rate over the six weeks among the clue settings whose
# mean energy is at most 0.95x the schedule's (`python -m leaderboard.tuning --dir
# leaderboard/results/band_sample`). Every option pinned, so the file keeps its meaning when
# the defaults change. Run with
#   clue-gym leaderboard --suite leaderboard/suites/band_sample.yaml --jobs 2
# (13 min here, 2 workers, revision 8572b41; the committed results/band_sample/ are its
# output). Its verdict: the band sample at margin 0.1, 4.4 % occupied violations against 5.2 %
# without it, at 0.947 against 0.946 of the schedule's energy (margin 0.25: 3.8 % at 0.952,
# over the cap); the static CLUE 6.3 against 8.0 %.
name: band_sample
description: >
  MPPI's band sample on the tuning set: online and static CLUE with and without it, February
  and August working weeks of Pittsburgh, Tucson and New York, seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["02-04:5", "08-05:5"]
  seeds: [0]
entries:
  # Every clue entry states max_points 1344, D_B's bound when it ran (14 days; 28 since
  # tuning round 6, online_data.yaml), so that its records stay its results; in a week's episode
  # after 7 days of history D_B never reaches either bound.
  - agent: clue
    options: {e_star: 1.0, fallback: banded, comfort_margin: 0.1, temperature: 0.05, max_points: 1344}
    sweep: {band_sample: [false, true]}
  - agent: clue
    label: clue margin 0.25
    options: {e_star: 1.0, fallback: banded, comfort_margin: 0.25, band_sample: true, temperature: 0.05, max_points: 1344}
  - agent: clue-static
    options: {e_star: 1.0, fallback: banded, comfort_margin: 0.1, temperature: 0.05}
    sweep: {band_sample: [false, true]}
  - agent: default-schedule
  # Added after the verdict, as a reference (it tunes nothing): the planning agents' fallback
  # on its own, the rule every zone the filter drops is handed to.
  - agent: banded-schedule
