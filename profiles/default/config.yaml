# Used by a bare `snakemake` in this folder (Snakemake's workflow profile).
cores: 2
printshellcmds: true
rerun-incomplete: true
