# Stage 2: the dynamic simulator. Trajectories of the configured faults without control, and
# the critical clearing times of the fault buses (with and without the motor models).


def no_control_targets():
    return [
        f"{RESULTS}/no_control/bus{f['bus']}_{f['duration_s']}s.csv"
        for f in config["no_control_faults"]
    ]


rule no_control:
    input:
        case=f"{CASE}.npz",
    output:
        trajectory=f"{RESULTS}/no_control/bus{{bus}}_{{duration}}s.csv",
        summary=f"{RESULTS}/no_control/bus{{bus}}_{{duration}}s.json",
    wildcard_constraints:
        bus=r"\d+",
        duration=r"\d+(\.\d+)?",
    params:
        config=sections(*SIMULATION),
    log:
        f"{LOGS}/no_control/bus{{bus}}_{{duration}}s.log",
    benchmark:
        f"{LOGS}/no_control/bus{{bus}}_{{duration}}s.benchmark.tsv"
    script:
        "../scripts/no_control.py"


def stability_buses():
    buses = list(config["faults"]["training"]["buses"])
    buses += [f["bus"] for f in config["faults"]["evaluation"]]
    return sorted(set(buses))


rule stability:
    input:
        case=f"{CASE}.npz",
    output:
        table=f"{RESULTS}/stability/critical_clearing.csv",
    params:
        config=sections(*SIMULATION),
        buses=stability_buses(),
    log:
        f"{LOGS}/stability.log",
    benchmark:
        f"{LOGS}/stability.benchmark.tsv"
    script:
        "../scripts/stability.py"
