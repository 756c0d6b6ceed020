# The README's main job: every agent family in the three cities over one January working week
# at reduced budgets, one table per city. Designed for <= 10 minutes on a 2-core machine with
# `clue-gym leaderboard --suite quick --jobs 2` (one torch thread per worker).
#
# Budget (estimates from per-decision costs on this machine, one thread; to be timed): the
# period 01-07:5 is Mon Jan 7 .. Fri Jan 11 (1991 calendar) = 480 decisions.
#   default-schedule, sinergym-rbc  ~2 s per city                                  ~  12 s
#   clue        30 s fit + 480 x ~70 ms                   ~65 s per city            ~ 195 s
#   clue-no-cb  the same GP and planner, no filter        ~65 s per city            ~ 195 s
#   de-mbrl-7d  7 days, K = 250 MPPI samples (measured here, one thread, shared machine:
#               ~5 s training + 480 x ~85 ms; K = 1000 cost ~360 ms a decision then, ~106 ms
#               on an idle thread since the ensemble speed-ups of 1673aa3: K = 1000 may fit)
#                                                         ~46 s per city            ~ 140 s
#   oracle-mpc  480 x ~85 ms at K = 1000                  ~45 s per city            ~ 135 s
#   total ~680 worker-seconds + ~5 s start per worker -> ~6 min wall with 2 workers.
name: quick
description: >
  Every agent family in Pittsburgh, Tucson and New York over one January working week
  (Jan 7-11), one seed, reduced budgets (DE-MBRL on 7 days with K = 250); about 6 minutes with
  --jobs 2 on a 2-core machine (estimated).
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["01-07:5"]
  seeds: [0]
entries:
  # Expensive jobs first: the pool then ends on the cheap ones (shorter tail).
  - agent: de-mbrl
    label: de-mbrl-7d
    options: {days: 7, samples: 250}
  - agent: clue
  - agent: clue-no-cb
  - agent: oracle-mpc
    label: oracle-mpc (upper bound)
  - agent: default-schedule
  - agent: sinergym-rbc
  # SB3 agents join quick only with a pretrained model (training them is minutes to hours):
  # clue-gym train --algo ppo --env CLUE-5Zone-Pittsburgh-v0 --steps 200000 --seed 0 --out models/
  # - agent: ppo
  #   cities: [Pittsburgh]
  #   options: {model: models/CLUE-5Zone-Pittsburgh-v0__ppo__0/agent.zip}
  # Table 3 for one city costs one CLUE fit (~35 s):
  # - kind: threshold
  #   agent: clue
  #   cities: [Pittsburgh]
