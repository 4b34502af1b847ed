# Small settings that run the whole DAG in a few minutes (CI):
#   snakemake --cores 2 --configfile config/smoke.yaml
# Keys here override config/config.yaml. Outputs go to their own folder so a smoke run never
# mixes with a full one.
results_dir: results/smoke
logs_dir: results/smoke/logs
figures_dir: results/smoke/figures
paper_pdf: results/smoke/paper/replication.pdf
paper_data_dir: results/smoke/paper/data
# no second case: its paper reads the smoke run alone
paper_compare: null
faults:
  training:
    buses: [4]
    durations_s: [0.0, 0.15]
  grid:
    durations_s: [0.1]
ars:
  iterations: 2
  directions: 2
  top_directions: 1
  # two hidden layers, as the paper's policy: with an initial policy of zero, a network of an
  # even number of weight matrices (one hidden layer) scores +theta and -theta alike and never
  # learns; tests/rl/test_smoke_learns.py checks that this one does
  hidden: [8, 8]
  checkpoint_every: 1
seeds: [0]
# every method with the one seed (config.yaml gives some their own five)
methods:
  sars_dual: {seeds: [0]}
  sars_feasible: {seeds: [0]}
  sars_step005: {seeds: [0]}
# a tiny search: 2^3 grid schedules and 2 halvings per bus, per fault
feasibility:
  grid_steps: 1
  start_steps: 1
  refine_candidates: 1
  bisections: 2

# two variants and their pair (with the tiny search above)
sensitivity:
  variants: [default, swing_torque, static_zp]
