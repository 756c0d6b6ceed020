# The safety table (issue #17): every agent under each fault scenario of
# envs.faults.FAULT_SCENARIOS and without it, Pittsburgh, Tucson and New York, a January and a
# July working week (Mon Jan 14 - Fri Jan 18, Mon Jul 15 - Fri Jul 19; each fault starts on
# the Tuesday at 08:00 and hits the core zone, zone 5, where it is a zone's), seed 0, every
# agent at its defaults (the learned ones fitted on the 7 days before the week, the SB3 ones
# the shipped Pittsburgh policies). Nothing is tuned on it. `clue-gym report --suite faults`
# writes safety.md / safety.csv beside the leaderboard tables (leaderboard/safety.py): each
# fault run against the same agent's run without the fault.
#   clue-gym leaderboard --suite faults --jobs 2
#   clue-gym leaderboard --suite faults --estimate      # how long, from finished job files
name: faults
description: >
  Every agent under each fault scenario (sensors that stick, drift, carry a bias or noise or
  drop out; an occupancy sensor that reads empty; the weather station down; a forecast 5 °C
  too warm; a thermostat that ignores or clamps its setpoints) and without it, a January and a
  July working week of the three cities, seed 0.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["01-14:5", "07-15:5"]
  seeds: [0]
  faults:
    - null
    - temperature-stuck
    - temperature-drift
    - temperature-bias
    - temperature-noise
    - temperature-dropout
    - occupancy-empty
    - weather-station-down
    - forecast-bias
    - thermostat-ignores
    - thermostat-clamped
entries:
  - agent: default-schedule
  - agent: sinergym-rbc
  - agent: banded-schedule
  - agent: clue
  - agent: clue-static
  - agent: clue-no-cb
  - agent: de-mbrl
    label: de-mbrl-7d
    options: {days: 7}
  - agent: oracle-mpc
    label: oracle-mpc (upper bound)
  - agent: ppo
    options: {model: "pretrained:ppo-pittsburgh"}
  - agent: sac
    options: {model: "pretrained:sac-pittsburgh"}
