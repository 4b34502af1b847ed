# The run whose figures and paper are committed (figures/, paper/replication.pdf): the
# default configuration with two of its five seeds, because each training takes about
# 12 minutes on a 2-core machine and the full default runs 15 (README, "Wall time").
#   snakemake --cores 2 --configfile config/committed.yaml
seeds: [0, 1]
