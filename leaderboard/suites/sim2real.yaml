# Sim2real (issue #19): every agent on EnergyPlus itself beside the same agent on the RC world,
# Pittsburgh, Tucson and New York, a January and a July working week (Mon Jan 14 - Fri Jan 18
# and Mon Jul 8 - Fri Jul 12, the 1991 calendar; not Jan 7, whose 7 days of history would
# reach back past Jan 1, which the RC world's TMY year wraps but EnergyPlus's one calendar
# year cannot), seed 0. The model-based agents in two
# settings on EnergyPlus: their 7 days of history collected on EnergyPlus itself (the label
# as on the RC world), and collected on the RC twin (`history_world: rc`, labelled
# "(RC history)"): a model fitted on the fast world, deployed on the slow one. PPO and SAC are
# the policies trained on the RC world (Pittsburgh) as shipped. The oracle has no EnergyPlus
# row: its model is the RC world's simulator. `clue-gym report --suite sim2real` writes the
# side-by-side table (sim2real.md; leaderboard.sim2real). Run with
#   clue-gym leaderboard --suite sim2real --jobs 2
name: sim2real
description: >
  Each agent on EnergyPlus against the same agent on the RC world: three cities, a January and
  a July working week, seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork, CLUE-5Zone-Pittsburgh-EnergyPlus-v0,
           CLUE-5Zone-Tucson-EnergyPlus-v0, CLUE-5Zone-NewYork-EnergyPlus-v0]
  periods: ["01-14:5", "07-08:5"]
  seeds: [0]
entries:
  - agent: de-mbrl
    label: de-mbrl-7d
    options: {days: 7, comfort_margin: 0.1}
  - agent: de-mbrl
    label: de-mbrl-7d (RC history)
    options: {days: 7, history_world: rc, comfort_margin: 0.1}
    cities: [CLUE-5Zone-Pittsburgh-EnergyPlus-v0, CLUE-5Zone-Tucson-EnergyPlus-v0,
             CLUE-5Zone-NewYork-EnergyPlus-v0]
  # Every clue entry states max_points 1344, D_B's bound when it ran (14 days; 28 since
  # tuning round 6, online_data.yaml), so that its records stay its results; in a
  # week's episode after 7 days of history D_B never reaches either bound (the January
  # cross-check's month does). Every planning entry states comfort_margin 0.1, the shared
  # margin when it ran (0.4 since tuning round 7, comfort_margin.yaml).
  - agent: clue
    options: {max_points: 1344, comfort_margin: 0.1}
  - agent: clue
    label: clue (RC history)
    options: {history_world: rc, max_points: 1344, comfort_margin: 0.1}
    cities: [CLUE-5Zone-Pittsburgh-EnergyPlus-v0, CLUE-5Zone-Tucson-EnergyPlus-v0,
             CLUE-5Zone-NewYork-EnergyPlus-v0]
  - agent: default-schedule
  - agent: banded-schedule
  - agent: sinergym-rbc
  - agent: ppo
    label: ppo (pretrained, Pittsburgh)
    options: {model: "pretrained:ppo-pittsburgh"}
  - agent: sac
    label: sac (pretrained, Pittsburgh)
    options: {model: "pretrained:sac-pittsburgh"}
  # The cross-check with the CLUE group's public EnergyPlus results for Pittsburgh January
  # (`python -m leaderboard.crosscheck`): the building's schedule and CLUE over the month, on
  # EnergyPlus and on the RC world.
  - agent: default-schedule
    cities: [Pittsburgh, CLUE-5Zone-Pittsburgh-EnergyPlus-v0]
    periods: [jan]
  - agent: clue
    options: {max_points: 1344, comfort_margin: 0.1}
    cities: [Pittsburgh, CLUE-5Zone-Pittsburgh-EnergyPlus-v0]
    periods: [jan]
