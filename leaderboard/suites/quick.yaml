# The README's main job: every agent family in the three cities over one January working week
# at reduced budgets, one table per city. Designed for <= 10 minutes on a 2-core machine with
# `clue-gym leaderboard --suite quick` (two workers, one torch thread each).
#
# The period 01-07:5 is Mon Jan 7 .. Fri Jan 11 (1991 calendar) = 480 decisions. Per job, one
# thread, two jobs sharing the machine (the timings of the run are in the closing note of #8):
#   default-schedule, sinergym-rbc  a few seconds
#   clue, clue-no-cb   ~30 s fit on 7 days + 480 x ~70 ms
#   de-mbrl-7d         7 days, ~5 s training + 480 x ~150 ms at K = 1000 (the paper's samples)
#   oracle-mpc         480 x ~85 ms at K = 1000
#   ppo, sac           pretrained on Pittsburgh (agents/model_free/pretrained/PROVENANCE.md has
#                      the commands), a few seconds; the paper suite trains them in the job
name: quick
description: >
  Every agent family in Pittsburgh, Tucson and New York over one January working week
  (Jan 7-11), one seed, reduced budgets (CLUE and DE-MBRL on 7 days; PPO and SAC pretrained on
  Pittsburgh, shipped in the package); about 5 minutes with two workers on a 2-core machine.
defaults:
  cities: [Pittsburgh, Tucson, NewYork]
  periods: ["01-07:5"]
  seeds: [0]
entries:
  # Expensive jobs first: the pool then ends on the cheap ones (shorter tail).
  - agent: de-mbrl
    label: de-mbrl-7d
    options: {days: 7}
  - agent: clue
  - agent: clue-no-cb
  - agent: oracle-mpc
    label: oracle-mpc (upper bound)
  - agent: default-schedule
  - agent: sinergym-rbc
  # Model-free, trained on Pittsburgh's TMY year (random 7-day episodes) and shipped as policy
  # files; in Tucson and New York they show how a policy trained in one climate transfers.
  - agent: ppo
    label: ppo (pretrained, Pittsburgh)
    options: {model: "pretrained:ppo-pittsburgh"}
  - agent: sac
    label: sac (pretrained, Pittsburgh)
    options: {model: "pretrained:sac-pittsburgh"}
  # Table 3 for one city costs one CLUE fit (~35 s):
  # - kind: threshold
  #   agent: clue
  #   cities: [Pittsburgh]
