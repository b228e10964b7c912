# Random forests of the kind of scenarios/random-forest.yaml: every run scatters 41 new trunks
# (radius 0.3-0.6 m, at least 1.6 m between trunk surfaces, 2 m clear around start and goal)
# over the same 20 m x 20 m and plans the diagonal crossing with Ipopt and with NLopt, with the
# scenario's settings (3 starts, screening, refinement until the dense check holds).
#
# The time limit is raised from the scenario's 60 s to 300 s per solve: a solve that stops at a
# time limit depends on the machine's speed and load (and Ipopt counts the CPU time of the whole
# process, so with --jobs 2 its limit comes twice as fast); max_iterations bounds the work the
# same way everywhere. docs/reproduction.md, "Campaigns", has the results and the time it takes.
name: forest-planning
base: ../scenarios/random-forest.yaml
mode: plan
runs: 1000
seed: 20260102
solvers: [ipopt, nlopt]
set:
  plan.solver.max_seconds: 300
scene:
  kind: random_forest
  count: 41
  radius: [0.3, 0.6]
  area: {min: [0, 0], max: [20, 20]}
  height: 10
  exponents: [2, 2, 10]
  min_gap: 1.6
  keep_out: 2.0
