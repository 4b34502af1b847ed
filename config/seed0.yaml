# The run whose figures and paper are committed (figures/, paper/replication.pdf): the
# default configuration with one seed and the paper's two methods, because a run of every
# seed and method takes hours on a 2-core machine (README, "Wall time").
#   snakemake --cores 2 --configfile config/seed0.yaml
trained_methods: [ars, sars]
seeds: [0]
