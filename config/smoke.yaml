# Small settings that run the whole DAG in a few minutes (CI):
#   snakemake --cores 2 --configfile config/smoke.yaml
# Keys here override config/config.yaml. Outputs go to their own folder so a smoke run never
# mixes with a full one.
results_dir: results/smoke
logs_dir: results/smoke/logs
figures_dir: results/smoke/figures
paper_pdf: results/smoke/paper/replication.pdf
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
  hidden: [8]
  checkpoint_every: 1
seeds: [0]
