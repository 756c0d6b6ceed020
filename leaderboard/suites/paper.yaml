# The paper's setup (issue #8): Pittsburgh, Tucson, New York x Jan 1-31 and Jul 1-31; every
# agent at the paper's settings, 5 seeds where results are stochastic (the MPPI planner, the
# learned models and the SB3 training all are; the two rule-based controllers are not).
#
# Budgets: CLUE (learning online from its 7 days on), CLUE static (fitted once on the 7 days)
# and CLUE w/o CB (online) on 7 days of data; DE-MBRL on 7, 183 and 1,250 days (the paper's
# 120,000 steps, plain schedule data), and at 1,250 days with MB²C's published objective
# (`de-mbrl-paper`); PPO 200,000 env steps (~3 min a job at ~1,250
# steps/s), SAC 20,000 env steps (~10 min a job at ~35 steps/s), both trained inside the job.
#
# Run time (estimated from per-decision costs on this 2-core machine, one thread per job; to be
# timed): 2,976 decisions a month. CLUE ~4 min a job (~30 s fit + ~70 ms a decision), oracle
# ~4.5 min (~85 ms), DE-MBRL ~18 min (~360 ms a decision at K = 1000, measured; training 5 s
# on 7 d, ~2.5 min on 183 d), PPO ~3 min, SAC ~10 min, a Table 2 seed ~3 min, a Table 3 fit
# ~35 s. About 40 worker-hours in all, more than half of it DE-MBRL: ~20 h with --jobs 2
# here, or far less on a Ray cluster (--backend ray). It resumes where it stopped, so it can
# run in pieces (e.g. `--suite paper` under `timeout`, repeated).
name: paper
description: >
  The paper's comparison: three cities x January and July, all agents at the paper's settings,
  5 seeds where stochastic; DE-MBRL on 7, 183 and 1,250 days; the knob sweep (Fig. 12), the
  data-efficiency curves (Fig. 9), Table 2 and Table 3.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: [jan, jul]
  seeds: [0, 1, 2, 3, 4]
entries:
  - agent: default-schedule
    seeds: [0]
  - agent: sinergym-rbc
    seeds: [0]
  # The planning agents' fallback on its own: what CLUE adds over the rule it falls back to.
  - agent: banded-schedule
    seeds: [0]
  - agent: clue
  - agent: clue-static
  - agent: clue-no-cb
  # CLUE before its fallback was chosen (issue #15, 3 seeds): the building's schedule as the
  # fallback and a 0.25 °C margin, the defaults its results ran with (moved here by
  # `python -m leaderboard.relabel` when the defaults changed).
  - agent: clue
    label: clue (schedule fallback)
    options: {fallback: schedule, comfort_margin: 0.25, band_sample: false, temperature: 0.05, max_points: 1344}
    seeds: [0, 1, 2]
  - agent: clue-static
    label: clue-static (schedule fallback)
    options: {fallback: schedule, comfort_margin: 0.25, band_sample: false, temperature: 0.05}
    seeds: [0, 1, 2]
  # DE-MBRL and the oracle before the planning agents shared CLUE's margin and fallback
  # (issue #15, seed 0): DE-MBRL with the 0.5 °C margin and the schedule as fallback, the oracle
  # with the schedule as fallback (which it never used: its model is exact), the defaults
  # their results ran with (moved here by `python -m leaderboard.relabel`). All four ran before
  # the band sample (`band_sample: false`, added to them when it became the default).
  - agent: de-mbrl
    label: de-mbrl-7d (margin 0.5, schedule fallback)
    options: {days: 7, comfort_margin: 0.5, fallback: schedule, band_sample: false, temperature: 0.05}
    seeds: [0]
  - agent: oracle-mpc
    label: oracle-mpc (upper bound, schedule fallback)
    options: {fallback: schedule, band_sample: false, temperature: 0.05}
    seeds: [0]
  # The planning agents before MPPI's band sample (issue #15; chosen on the tuning weeks,
  # leaderboard/suites/band_sample.yaml): CLUE and CLUE static seeds 0-2, DE-MBRL and the
  # oracle seed 0, at the shared margin and banded fallback (moved here by
  # `python -m leaderboard.relabel` when the default changed).
  - agent: clue
    label: clue (no band sample)
    options: {band_sample: false, temperature: 0.05, max_points: 1344, comfort_margin: 0.1}
    seeds: [0, 1, 2]
  - agent: clue-static
    label: clue-static (no band sample)
    options: {band_sample: false, temperature: 0.05, comfort_margin: 0.1}
    seeds: [0, 1, 2]
  - agent: de-mbrl
    label: de-mbrl-7d (no band sample)
    options: {days: 7, band_sample: false, temperature: 0.05, comfort_margin: 0.1}
    seeds: [0]
  - agent: oracle-mpc
    label: oracle-mpc (upper bound, no band sample)
    options: {band_sample: false, temperature: 0.05}
    seeds: [0]
  # The planning agents before MPPI's temperature η of Eq. 13 was chosen (0.05 to 0.02, issue
  # #15; leaderboard/suites/mppi.yaml on the tuning weeks): CLUE and CLUE static seeds 0-2,
  # DE-MBRL and the oracle seed 0, with the band sample (moved here by
  # `python -m leaderboard.relabel` when the default changed). The four entries above also ran
  # at 0.05, which they now state.
  - agent: clue
    label: clue (η 0.05)
    options: {temperature: 0.05, max_points: 1344, comfort_margin: 0.1}
    seeds: [0, 1, 2]
  - agent: clue-static
    label: clue-static (η 0.05)
    options: {temperature: 0.05, comfort_margin: 0.1}
    seeds: [0, 1, 2]
  - agent: de-mbrl
    label: de-mbrl-7d (η 0.05)
    options: {days: 7, temperature: 0.05, comfort_margin: 0.1}
    seeds: [0]
  - agent: oracle-mpc
    label: oracle-mpc (upper bound, η 0.05)
    options: {temperature: 0.05}
    seeds: [0]
  # Online CLUE before its D_B bound was chosen (14 to 28 days, issue #15; tuning round 6,
  # leaderboard/suites/online_data.yaml): seeds 0-2 at η 0.02 with the band sample (moved here
  # by `python -m leaderboard.relabel` when the default changed). The three clue entries above
  # also ran at 14 days (1,344 points), which they now state.
  - agent: clue
    label: clue (D_B 14 d)
    options: {max_points: 1344, comfort_margin: 0.1}
    seeds: [0, 1, 2]
  # CLUE and CLUE static before the comfort margin was chosen again (0.1 to 0.4 °C, issue #15;
  # tuning round 7, leaderboard/suites/comfort_margin.yaml): seeds 0-2 at η 0.02 with the band
  # sample, CLUE at D_B 28 days (moved here by `python -m leaderboard.relabel` when the default
  # changed). Every entry above that ran at 0.1 now states it.
  - agent: clue
    label: clue (margin 0.1)
    options: {comfort_margin: 0.1}
    seeds: [0, 1, 2]
  - agent: clue-static
    label: clue-static (margin 0.1)
    options: {comfort_margin: 0.1}
    seeds: [0, 1, 2]
  - agent: de-mbrl
    label: de-mbrl-7d
    options: {days: 7}
  - agent: de-mbrl
    label: de-mbrl-183d
    options: {days: 183}
  # The paper's budget (issue #20): ~120,000 steps = 1,250 days of the building's plain schedule
  # (no operator overrides, as the paper's data), the TMY year repeated with weather noise in
  # chunks that never contain an evaluated day (agents.de_mbrl.data.history_chunks); beside it
  # MB²C's objective as published: no λσ term and no comfort margin.
  - agent: de-mbrl
    label: de-mbrl-1250d
    options: {days: 1250, perturb: false}
  - agent: de-mbrl
    label: de-mbrl-paper
    options: {days: 1250, perturb: false, uncertainty_weight: 0.0, comfort_margin: 0.0}
  - agent: oracle-mpc
    label: oracle-mpc (upper bound)
  - agent: ppo
    label: ppo-200k
    options: {steps: 200000}
  - agent: sac
    label: sac-20k
    options: {steps: 20000}
  # Fig. 12, the knob: CLUE's e* (the error threshold translated into the filter's epsilon);
  # e* = 1.0 (chosen on the tuning suite) is the main `clue` row.
  - agent: clue
    label: clue
    periods: [jan]
    seeds: [0, 1, 2]
    sweep: {e_star: [0.3, 0.5, 1.5]}
  # Fig. 9, data efficiency: cumulative reward against days of data, Pittsburgh January and
  # July, three seeds (issue #20): CLUE at 2, 7, 14, 30 days, DE-MBRL at 7, 30, 90, 183, 365
  # and 1,250 (the 7-day and 183-day points are the main rows' jobs).
  - agent: clue
    label: clue
    cities: [Pittsburgh]
    seeds: [0, 1, 2]
    sweep: {days: [2, 14, 30]}
  - agent: de-mbrl
    label: de-mbrl
    cities: [Pittsburgh]
    seeds: [0, 1, 2]
    sweep: {days: [30, 90, 365, 1250]}
  # Table 2: DE vs GP vs GP-M uncertainty, one job per seed (agents.uncertainty_comparison).
  - kind: uncertainty
  # Table 3: e* -> epsilon translation of the fitted CLUE agents.
  - kind: threshold
    agent: clue
# Fig. 10 and 11 show each agent at its current defaults; the earlier settings' rows above
# stay in the tables.
figures:
  - clue
  - clue-static
  - clue-no-cb
  - de-mbrl-7d
  - de-mbrl-183d
  - de-mbrl-1250d
  - de-mbrl-paper
  - oracle-mpc (upper bound)
  - ppo-200k
  - sac-20k
  - default-schedule
  - banded-schedule
  - sinergym-rbc
