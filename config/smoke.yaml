# Small settings that run the whole DAG in a few minutes (CI):
#   snakemake --cores 2 --configfile config/smoke.yaml
# Keys here override config/config.yaml. Outputs go to their own folder so a smoke run never
# mixes with a full one.
results_dir: results/smoke
logs_dir: logs/smoke
