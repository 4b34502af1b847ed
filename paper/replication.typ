// The replication paper, a ReScience C style replication report. Compiled by the workflow's
// rule `paper` (typst from PyPI) from the files of config paper_data_dir (safeshed.paper):
// every number comes from a generated file or the configuration, none is typed here. The
// digits that remain are the original paper's figure and section numbers and the years of
// the references.
#let input(name) = sys.inputs.at(name)
#let S = json(input("summary"))
#let P = json(input("inputs"))
#let C = P.config
#let cct = csv(input("stability"), row-type: dictionary)
#let pf = csv(input("powerflow"), row-type: dictionary)
#let reach = csv(input("reach"), row-type: dictionary)
#let feas = csv(input("feasibility"), row-type: dictionary)
#let sens = csv(input("sensitivity"), row-type: dictionary)
#let fig(name) = input("figures") + "/" + name + ".pdf"
// A second case read beside this one (config paper_compare: its own run's files, from its
// data folder), and each case's pairs of modelling choices that change a verdict neither
// changes alone (found by safeshed.paper.pair_study, in inputs.json).
#let CP = C.at("paper_compare", default: none)
#let pair-studies = P.at("pairs", default: (:))
#let cases = ((label: "this case", S: S, feas: feas, sens: sens,
               pairs: pair-studies.at("this", default: none)),) + if CP == none { () } else {
  ((label: "the " + CP.name, S: json(input("compare_summary")),
    feas: csv(input("compare_feasibility"), row-type: dictionary),
    sens: csv(input("compare_sensitivity"), row-type: dictionary),
    pairs: pair-studies.at("compare", default: none)),)
}

// Numbers as the data give them: a CSV cell is text, empty when missing.
#let value(x) = if x == none or x == "" { none } else { float(x) }
#let num(x, digits: 3) = { let v = value(x); if v == none [--] else { str(calc.round(v, digits: digits)) } }
#let pct(x) = { let v = value(x); if v == none [--] else { str(calc.round(100 * v, digits: 0)) + " %" } }
// yes/no from a JSON boolean or a table's yes/no (or pandas' True/False) cell
#let yes(b) = if b == true or b == "yes" or b == "True" [yes] else if b == false or b == "no" or b == "False" [no] else [--]
#let is-yes(b) = b == true or b == "yes" or b == "True"
// a range, one value when its ends agree
#let span(lo, hi, f: pct) = if value(lo) == none [--] else if f(lo) == f(hi) [#f(lo)] else [#f(lo) to #f(hi)]
#let name(key) = P.controller_names.at(key, default: key)
#let list-of(items) = if items.len() < 2 { items.join() } else { items.slice(0, -1).join(", ") + " and " + items.last() }
#let seconds(x) = str(x) + " s"
#let plural(n, word) = str(n) + " " + word + if n != 1 { "s" }

// The worst margin to the envelope of a metrics row (pu, >= 0: met): the least, over observed
// buses and windows, of the lowest |V| from the window's start on less the window's level.
#let margin(r) = {
  let gaps = C.case.observed_buses.map(b => range(C.envelope.min_v_pu.len()).map(k => {
    let v = r.at("min_v_bus" + str(b) + "_from_window" + str(k) + "_pu", default: none)
    if v == none { none } else { value(v) - C.envelope.min_v_pu.at(k) }
  })).flatten()
  if gaps.contains(none) or gaps.len() == 0 { none } else { calc.min(..gaps) }
}

#let standard = S.roles.standard
#let safe = S.roles.safe
#let fault-start = C.simulation.fault.start_s
#let eval-faults = C.faults.evaluation
#let first-bus = eval-faults.at(0).bus
#let step-ms = num(C.simulation.step_s * 1000, digits: 1)
#let controllable = S.baselines.max_shed.at(0).shed_mw
#let method-seeds(m) = S.training.filter(r => r.method == m)
#let rule-of(m) = C.methods.at(m).at("lambda_rule", default: "heuristic")
#let safe-methods = C.trained_methods.filter(m => C.methods.at(m).at("safe", default: false))
// a method's upper bound of lambda: its own entry's over the ars section's
#let lambda-max(m) = C.methods.at(m).at("lambda_max", default: C.ars.lambda_max)

#set document(title: "Safe reinforcement learning for emergency load shedding of power systems: a replication",
              date: none)
#set page(paper: "a4", margin: (x: 2cm, y: 2.2cm), numbering: "1")
#set text(size: 10pt)
#set par(justify: true)
#set heading(numbering: "1.")
#show table: set text(size: 8pt)
#show table: set par(justify: false)
#show figure.caption: set text(size: 8.5pt)

#align(center)[
  #set par(justify: false)
  #text(size: 15pt, weight: "bold")[Safe reinforcement learning for emergency load shedding of power systems: a replication]
  #v(0.3em)
  #P.release.authors.join(", ")
]

#let commits = P.training_commits.values().map(g => g.commit).dedup()
#let compute-h = S.training.map(r => r.compute_s).sum(default: 0) / 3600
#block(stroke: 0.4pt, inset: 8pt, width: 100%)[
  #set text(size: 8.5pt)
  #grid(columns: (auto, 1fr), column-gutter: 1em, row-gutter: 0.5em,
    [*Replication of*], [T. L. Vu, S. Mukherjee, T. Yin, R. Huang, J. Tan and Q. Huang, "Safe
      Reinforcement Learning for Emergency Load Shedding of Power Systems" @vu-safe-ars.],
    [*Version*], [#P.release.version, released #P.release.date (`CITATION.cff`)],
    [*Code*], [training at commit#if commits.len() > 1 [s] #commits.map(c => if c == none [unknown] else [#raw(c)]).join(", ")#if P.training_commits.values().any(g => g.dirty == true) [ (with uncommitted changes)]],
    [*Compute*], [#num(compute-h, digits: 2) h of training over #plural(S.training.len(), "run") (the sum of the
      iterations' times) on #P.platform.cpu (#P.platform.machine, #P.platform.libc)],
  )
]

#let verdicts-of(summary) = summary.claims.map(c => c.id + ": " + c.verdict).join(", ")
#let verdicts = verdicts-of(S) + if CP != none { "; on the " + CP.name + ", " + verdicts-of(cases.at(1).S) }

*Abstract.* Vu et al. @vu-safe-ars train emergency load-shedding policies against
fault-induced delayed voltage recovery (FIDVR) on the IEEE 39-bus system with Augmented
Random Search (ARS) @mania-ars and with a safe ARS whose reward adds a Lagrangian safety
term, and report that the safe policy meets the transient voltage recovery criterion on a
trained fault at bus #first-bus and on an unseen fault at bus #eval-faults.at(1).bus, where
standard ARS does not. We rebuilt the study in the open, with our own simulator, and
trained #list-of(C.trained_methods.map(m => name(m) + " (" + plural(method-seeds(m).len(), "seed") + ")")).
Our verdicts on the paper's #S.claims.len() claims are: #verdicts. Every number and figure in this
document is generated by the workflow.

= Introduction

Load shedding is the last line of defence against FIDVR: after a fault, stalled air
conditioner motors hold the voltage down for seconds @nerc-fidvr. The original paper
@vu-safe-ars, from the group that earlier trained load-shedding policies with deep
reinforcement learning @huang-drl and with a parallel ARS @huang-accelerated-ars, adds a
safety function $f$ (the margin of each observed voltage to the recovery criterion) to the
ARS reward, weighted by a multiplier $lambda$ that grows while training violates safety.
Its evaluation (its section IV, Test Results, Figs. 3 to 6) makes #S.claims.len() claims about #eval-faults.len()
faults. We replicate them with a simulator, an environment and a learner written from the
paper and the authors' published configurations, and test each claim over seeds.

= Reproducibility summary

*Scope.* The #S.claims.len() claims of the original's section IV, on the IEEE 39-bus system with the
authors' FIDVR load centre; standard and safe ARS trained on the paper's training tasks;
#plural(S.baselines.len(), "baseline") that need no learning; a generalisation grid; a search of the action space
on every fault; the sensitivity of the result to the modelling choices.

*What was easy.* The learning problem: the paper gives the envelope, the faults, the
observed and controlled buses, the structure of the reward and of safe ARS (its
Algorithm 1), and the authors' earlier open configurations give the reward coefficients and
the ARS settings.

*What was hard.* The simulator. The paper used GridPACK @gridpack, which we did not run;
we wrote one and checked it against ANDES @andes (@simulator). The A/C motor model
@wecc-ac-motor is discontinuous (stall, restart, contactor and thermal relays), and where
its discrete logic acts within a step changes the results; the swing-equation form and the
fault impedance matter at the margins where the claims are decided (@sensitivity).

*What the original did not give.* The initial value and bounds of $lambda$, the seeds, the
initial weights, the horizon of an episode, the fault impedance, the UVLS settings of a
comparison, the number of runs behind each figure, and the case data of generator 31's
exciter and governor (commented out in the authors' files). We chose each and say so in
the table of @setup.

= Methods

== System

The IEEE 39-bus system with the authors' FIDVR load centre#if C.case.load_centre.buses.len() > 0 [: new load buses
#list-of(C.case.load_centre.buses.map(b => str(b.load_bus))) fed from buses
#list-of(C.case.load_centre.buses.map(b => str(b.bus))) through transformers,] else [, whose load buses the case's tables hold already,] and A/C
compressor motors carrying #pct(C.case.motor_share) of the load at buses
#list-of(C.case.motor_buses.map(str)). Load can be shed at buses
#list-of(C.case.controlled_buses.map(str))#if C.case.load_centre.buses.len() > 0 [ (behind the paper's buses
#list-of(C.case.load_centre.buses.filter(b => C.case.controlled_buses.contains(b.load_bus)).map(b => str(b.bus))))]; the observed buses are
#list-of(C.case.observed_buses.map(str)). Our power flow gives
#num(pf.find(r => r.bus == str(first-bus)).v_pu, digits: 5) pu at bus #first-bus.

#figure(image(fig("fig1_envelope"), width: 55%),
  caption: [The transient voltage recovery criterion of this run (the paper's Fig. 1): after
  fault clearing, every observed voltage must stay out of the grey area.])

#figure(image(fig("fig2_oneline"), width: 90%),
  caption: [The IEEE 39-bus system with the FIDVR load centre (the paper's Fig. 2), drawn
  from the case tables and `config/case/ieee39/bus_coordinates.csv`.])

== Simulator <simulator>

Ours (Numba) follows the PSS/E model descriptions: modified Euler at #step-ms ms with a full network solution each stage,
GENROU with saturation, GENCLS, IEEET1, TGOV1, IEEEG1, GAST, IEESGO and the ACMTBLU1 motor
(stall, restart, thermal, contactor and under-voltage relays). This run's machines use the
*#C.simulation.swing_equation* form of the swing equation
#if C.simulation.swing_equation == "power" [(PSS/E and GridPACK: mechanical power divided by speed)] else [(ANDES: $2H dot(omega) = P_m - D omega - T_e$)].

#let peer = P.peer_check
#let measured = peer.measured.at(C.simulation.swing_equation, default: none)
#let within = measured != none and measured.max_dv_pu < peer.bounds.max_dv_pu and measured.max_dangle_deg < peer.bounds.max_dangle_deg
The test suite checks the simulator against ANDES @andes on a fault at bus
#peer.fault.bus of #seconds(peer.fault.duration_s) (fault reactance #peer.fault.x_pu pu,
motors as static loads), with bounds after clearing of #peer.bounds.max_dv_pu pu on every
bus voltage and #peer.bounds.max_dangle_deg degrees on rotor angles
(`safeshed.export.peer.PEER_CHECK`).
#if measured == none [The agreement with this run's swing-equation form was not measured.] else [
  With this run's #C.simulation.swing_equation form the differences measured are
  #measured.max_dv_pu pu and #measured.max_dangle_deg degrees:
  #if within [within the bounds.] else [beyond the bounds, since ANDES uses the other form;
  with ANDES's form they are #peer.measured.torque.max_dv_pu pu and
  #peer.measured.torque.max_dangle_deg degrees, within them. The difference is the
  convention, not a model error.]
]
The A/C motors' discrete logic runs #raw(C.simulation.motor_logic)
#if C.simulation.motor_logic == "convergent" [(the contactor follows the filtered voltage
within the step and the regions are re-classified after every event, which meets the
step-convergence bound of our tests at the #step-ms\-ms step; GridPACK, like PSS/E, acts
once per step, after it)] else [(once per step, after it, as GridPACK and PSS/E)].

== Setup, and where each value comes from <setup>

The values below are those of this run (`config/config.yaml`). The source column says who
gives each: *paper*, what the original states; *authors' configuration*, what only the
authors' published configurations of their earlier open work give; *ours*, what neither
gives and we chose.

#let envelope-text = C.envelope.after_clearing_s.zip(C.envelope.min_v_pu).map(p => "≥ " + str(p.at(1)) + " pu from +" + seconds(p.at(0))).join("; ")
#let fault = C.simulation.fault
#let dual-rules = safe-methods.filter(m => rule-of(m) == "dual_gradient")
#table(
  columns: (auto, 1fr, auto),
  stroke: 0.4pt,
  [*setting*], [*value*], [*source*],
  [envelope (after clearing)], [#envelope-text], [paper],
  [training faults], [every bus of #C.faults.training.buses.map(str).join(", ") × every duration of #C.faults.training.durations_s.map(seconds).join(", ") (a duration of zero: no fault), from a flat start], [paper],
  [evaluation faults], [#eval-faults.map(f => "bus " + str(f.bus) + ", " + seconds(f.duration_s)).join("; ")], [paper],
  [fault start], [#seconds(fault.start_s), self-cleared], [paper],
  [observed, controlled buses], [#C.case.observed_buses.map(str).join(", ")\; #C.case.controlled_buses.map(str).join(", ")], [paper],
  [shed per control step], [at most #pct(C.environment.max_shed_per_step) of a bus's initial load], [paper],
  [reward and safe ARS], [structure of eq. 1; $lambda f$ added to the reward, $lambda$ updated after each iteration, within bounds], [paper],
  [control step, sample, history], [#seconds(C.environment.control_step_s), #seconds(C.environment.sample_s), #C.environment.history samples], [authors' configuration],
  [reward $c_1, c_2, c_3$], [#(C.reward.c1), #(C.reward.c2), #(C.reward.c3)\; pre-fault penalty #(C.reward.pre_fault_penalty)\; unstable #(C.reward.unstable_reward)], [authors' configuration],
  [ARS], [#C.ars.iterations iterations, $N$ = #C.ars.directions, $b$ = #C.ars.top_directions, $alpha$ = #C.ars.step_size, $nu$ = #C.ars.noise, decay #C.ars.decay, hidden layers #C.ars.hidden.map(str).join(" × ")], [authors' configuration],
  [integration step], [#step-ms ms], [authors' configuration],
  [tasks per direction], [every training task, for $+delta$ and $-delta$ (#(2 * C.ars.directions) rollouts of each task per iteration)], [ours],
  [initial weights], [#if C.ars.init_scale == 0 [all zero] else [normal, scale #C.ars.init_scale]], [ours],
  [$lambda$], [initial #(C.ars.lambda_init), bounds #(C.ars.lambda_min) to #(C.ars.lambda_max)], [ours],
  [$lambda$ rule], [heuristic: double after an iteration with a violation, else halve#if dual-rules.len() > 0 [; dual rule (#dual-rules.map(name).join(", ")): $lambda arrow.l "clip"(lambda - eta macron(f))$, $macron(f)$ the iteration's mean safety value, $eta$ = #C.ars.lambda_step]], [heuristic: paper; dual rule and $eta$: ours],
  [episode], [#seconds(C.simulation.horizon_s) from the flat start; ends early, with reward #C.reward.unstable_reward, once an observed voltage is below #C.reward.unstable_v_pu pu from #seconds(C.reward.unstable_after_clearing_s) after clearing on], [ours],
  [fault impedance], [#fault.r_pu + j#fault.x_pu pu (bolted)], [ours],
  [UVLS baseline], [#C.baselines.uvls.stages.map(s => "below " + str(s.below_v_pu) + " pu for " + seconds(s.delay_s) + " sheds " + str(100 * s.shed_fraction) + " %").join("; ")], [ours],
  [seeds], [#C.trained_methods.map(m => name(m) + ": " + method-seeds(m).map(r => str(r.seed)).join(", ")).join("; ")\; figures show seed #S.figure_seed], [ours],
)

== The verdict rule

A claim is a set of statements about one method's run on one fault: that a bus does or
does not recover to a level of the envelope by its time (judged on the lowest voltage from
that time to the end of the run, on every #step-ms\-ms step), or that the whole envelope is
or is not met. Training sees less: the safety function $f$ of its reward is taken on the
observation samples, every #seconds(C.environment.sample_s) (the paper's eq. 2), so a run
whose $f$ is never negative can still dip below the envelope between two samples, and our
verdicts count such a dip as a miss. A seed agrees when every statement of the claim holds for its run. Over the
seeds, the fraction that agree has a Clopper-Pearson @clopper-pearson interval at
#pct(S.confidence) confidence: the claim is *reproduced* when the interval lies above
#P.verdict_threshold, *not reproduced* when it lies below #P.verdict_threshold, and
*inconclusive* otherwise. The figure seed (#S.figure_seed, the configuration's
`evaluation.figure_seed`, fixed before training) only chooses the run the figures draw.
#let inferred = S.claims.filter(c => c.inferred).map(c => c.id)
#if inferred.len() > 0 [#list-of(inferred) #if inferred.len() == 1 [is] else [are] inferred
from the original's figures: its text says only that safe ARS does better.]

= Results, claim by claim

#table(
  columns: (auto, 1fr),
  stroke: 0.4pt,
  [*id*], [*the paper's claim*],
  ..S.claims.map(c => ([#c.id], [#c.paper])).flatten(),
)

// a claim's cells; the verdict on one line (a reader's tools read the table's rows)
#let claim-cells(c) = if c == none { ([--], [--], [--]) } else {
  ([#c.seeds_agreeing of #c.seeds], [#span(c.fraction_low, c.fraction_high)],
   [*#c.verdict.replace(" ", "\u{a0}")*])
}
#if CP == none {
  table(
    columns: (auto, auto, auto, auto, auto, auto),
    stroke: 0.4pt,
    [*claim*], [*method*], [*fault bus*], [*seeds agreeing*], [*interval*], [*verdict*],
    ..S.claims.map(c => ([#c.id], [#name(c.method)], [#c.bus], ..claim-cells(c))).flatten(),
  )
} else [
  Each claim is judged on both cases: this one and #cases.at(1).label (its own run, with its
  own trainings; `docs/cases.md`).
  #let other = cases.at(1).S
  #table(
    columns: (auto, auto, auto, auto, auto, auto, auto, auto, auto),
    stroke: 0.4pt,
    table.header(
      table.cell(rowspan: 2)[*claim*], table.cell(rowspan: 2)[*method*],
      table.cell(rowspan: 2)[*fault bus*], table.cell(colspan: 3)[*this case*],
      table.cell(colspan: 3)[*#CP.name*],
      [*seeds agreeing*], [*interval*], [*verdict*], [*seeds agreeing*], [*interval*], [*verdict*]),
    ..S.claims.map(c => {
      let o = other.claims.find(x => x.id == c.id)
      ([#c.id], [#name(c.method)#if o != none and o.method != c.method [ (#CP.name: #name(o.method))]],
       [#c.bus], ..claim-cells(c), ..claim-cells(o))
    }).flatten(),
  )
]

Statement by statement: what the paper says, the figure seed's lowest voltage from the
window's time on (the lowest after clearing for the whole envelope), and the seeds for
which the statement holds.

#table(
  columns: (auto, auto, auto, auto, auto, auto, auto),
  stroke: 0.4pt,
  [*claim*], [*bus*], [*window*], [*paper: met*], [*ours: min V (pu)*], [*ours: met*], [*seeds agreeing*],
  ..S.claims.map(c => c.statements.map(st => ([#c.id], [#(if st.bus == none [all] else [#st.bus])],
    [#st.window], [#yes(st.paper_met)], [#num(st.ours_min_v_pu, digits: 4)], [#yes(st.ours_met)],
    [#st.seeds_agreeing of #c.seeds]))).flatten().flatten(),
)

Per claim, the figure seed's run: lowest observed voltage after clearing, the worst margin to
the envelope (pu; at or above zero: met), the smallest value of the safety function $f$ and
the load shed.

#table(
  columns: (auto, auto, auto, auto, auto),
  stroke: 0.4pt,
  [*claim*], [*min V (pu)*], [*margin (pu)*], [*min f*], [*shed (MW)*],
  ..S.claims.map(c => ([#c.id], [#num(c.figure_seed.min_v_after_clearing_pu)],
    [#num(margin(c.figure_seed), digits: 4)],
    [#num(c.figure_seed.f_min)], [#num(c.figure_seed.shed_mw, digits: 1)])).flatten(),
)

#for c in S.claims.filter(c => c.ours_envelope_met) [
  In claim #c.id, at the figure seed (#S.figure_seed), #name(c.method) meets the envelope on the bus-#c.bus fault by shedding
  #num(c.figure_seed.shed_mw, digits: 1) MW of the #num(controllable, digits: 1) MW of
  controllable load (#pct(c.figure_seed.shed_mw / controllable)).
]

#for r in P.responses {
  figure(image(fig(r.name), width: 62%),
    caption: [As the paper's Fig. #r.number: #r.controller (seed #S.figure_seed) on the fault
    at bus #r.bus. Top: voltages at the observed buses, a colour and a dash pattern per bus,
    and the envelope (grey: not allowed); a triangle marks the lowest point of each stretch
    below the envelope. Bottom: remaining fraction of each controlled bus's load, a line
    style per bus.])
}

== Baselines

#plural(S.baselines.len(), "controller") that need no learning frame the policies: #name("no_control")\; the
#name("uvls") relay (the industry practice); and the #name("max_shed"),
#pct(C.environment.max_shed_per_step) of every controlled bus's load per control step from
the fault on until nothing is left. The last is not a good policy (it sheds all the
controllable load) but it buys the most early voltage support a policy can.

#let base_rows = ("no_control", "uvls", "max_shed").map(key => S.baselines.at(key).map(r => (key, r))).flatten().chunks(2)
#table(
  columns: (auto, auto, auto, auto, auto, auto, auto),
  stroke: 0.4pt,
  [*controller*], [*fault bus*], [*envelope met*], [*min V after clearing (pu)*], [*margin (pu)*], [*min f*], [*shed (MW)*],
  ..base_rows.map(((key, r)) => ([#name(key)], [#r.bus], [#yes(r.envelope_met)], [#num(r.min_v_after_clearing_pu)],
    [#num(margin(r), digits: 4)], [#num(r.f_min)], [#num(r.shed_mw, digits: 1)])).flatten(),
)

#figure(image(fig("baselines_comparison"), width: 100%),
  caption: [Lowest observed voltage and total load shed on both evaluation faults:
  #list-of(("no_control", "uvls", "max_shed", standard, safe).map(name))\; the last two
  are the policies of the figure seed (#S.figure_seed).])

== Statistics over seeds

#table(
  columns: (auto, auto, auto, auto, auto, auto),
  stroke: 0.4pt,
  [*controller*], [*fault bus*], [*runs meeting the envelope*], [*#pct(S.confidence) interval*], [*shed (MW), mean*], [*#pct(S.confidence) interval*],
  ..S.seed_statistics.map(r => ([#name(r.controller)], [#r.bus], [#r.envelope_met_runs of #r.runs],
    [#span(r.fraction_low, r.fraction_high)], [#num(r.shed_mw_mean, digits: 1)],
    [#span(r.shed_mw_low, r.shed_mw_high, f: x => num(x, digits: 1))])).flatten(),
)

#figure(image(fig("seed_statistics"), width: 100%),
  caption: [Over seeds: fraction of runs meeting the envelope (Clopper-Pearson interval)
  and load shed (Student-t interval). Baselines are deterministic: one run each.])

== Generalisation

#table(
  columns: (auto, auto, auto, auto, auto),
  stroke: 0.4pt,
  [*controller*], [*fault duration (s)*], [*faults*], [*meeting the envelope (mean over seeds)*], [*shed (MW), mean*],
  ..S.generalisation.map(r => ([#name(r.controller)], [#r.duration_s], [#r.faults],
    [#pct(r.envelope_met_fraction)], [#num(r.shed_mw_mean, digits: 1)])).flatten(),
)

#figure(image(fig("generalisation"), width: 100%),
  caption: [Every bus without a generator, faulted for each grid duration. Left: fraction of
  seeds whose policy meets the envelope. Right: worst margin to the envelope in pu (mean
  over seeds; red: below it).])

== Training

#figure(image(fig("training_curves"), width: 100%),
  caption: [Mean episode reward, $lambda$ and the fraction of rollouts violating safety per
  iteration, every method and seed.])

#table(
  columns: (auto, auto, auto, auto, auto, auto),
  stroke: 0.4pt,
  [*method*], [*seed*], [*iterations*], [*compute time (min)*], [*final $lambda$*], [*final violating fraction*],
  ..S.training.map(r => ([#name(r.method)], [#r.seed], [#r.iterations], [#num(r.compute_s / 60, digits: 1)],
    [#if safe-methods.contains(r.method) [#num(r.final_lambda, digits: 3)] else [--]],
    [#num(r.final_violation_fraction, digits: 2)])).flatten(),
)

= Sensitivity and feasibility <sensitivity>

== What any policy could do

For every training and evaluation fault, a search of the action space itself
(`safeshed.eval.feasibility`): whole steps of #pct(C.environment.max_shed_per_step) at
consecutive control steps, up to #C.feasibility.grid_steps per bus, every combination, from
each of the first #C.feasibility.start_steps control steps of the fault, then
#C.feasibility.bisections halvings of each bus's last step. It is a search, not a proof: "no"
means no schedule of that family meets the envelope, so the least MW is an upper bound of
what a policy needs and the best min $f$ a lower bound of what one reaches. Beside it, the
#name("max_shed"), #name("uvls") and #name(safe) (over seeds) where they were run.

#let on-eval(rows, bus, duration) = rows.find(r => r.bus == bus and calc.abs(r.duration_s - duration) < 1e-9)
#let safe-stat(bus, duration) = S.seed_statistics.find(r => r.controller == safe and r.bus == bus and calc.abs(r.duration_s - duration) < 1e-9)
#let feas-row(r) = {
  let bus = int(r.bus)
  let duration = float(r.duration_s)
  let most = on-eval(S.baselines.max_shed, bus, duration)
  let most-reach = reach.find(q => int(q.bus) == bus and calc.abs(float(q.duration_s) - duration) < 1e-9)
  let uvls = on-eval(S.baselines.uvls, bus, duration)
  let learned = safe-stat(bus, duration)
  ([#bus], [#seconds(duration)], [#r.fault_set], [#yes(r.feasible)], [#num(r.least_shed_mw, digits: 1)],
   [#num(r.best_min_f)],
   [#if most != none [#yes(most.envelope_met), #num(most.shed_mw, digits: 0) MW] else if most-reach != none [#yes(most-reach.envelope_met), #num(most-reach.shed_mw, digits: 0) MW] else [--]],
   [#if uvls != none [#yes(uvls.envelope_met), #num(uvls.shed_mw, digits: 0) MW] else [--]],
   [#if learned != none [#learned.envelope_met_runs of #learned.runs, #num(learned.shed_mw_mean, digits: 0) MW] else [--]])
}
#table(
  columns: (auto, auto, auto, auto, auto, auto, auto, auto, auto),
  stroke: 0.4pt,
  [*fault bus*], [*duration*], [*set*], [*feasible*], [*least MW found*], [*best min f*],
  [*#name("max_shed"): met, shed*], [*#name("uvls"): met, shed*], [*#name(safe): runs met, mean shed*],
  ..feas.map(feas-row).flatten(),
)

#let training-feas = feas.filter(r => r.fault_set.contains("training"))
#let training-ok = training-feas.filter(r => is-yes(r.feasible))
Of the #plural(training-feas.len(), "training task"), the search makes
#training-ok.len() safe#if training-ok.len() > 0 [ (#training-ok.map(r => "bus " + r.bus + ", " + seconds(float(r.duration_s))).join("; "))].
#if training-ok.len() < training-feas.len() [While any training task cannot be made safe, every iteration of safe ARS sees a violation.]

Critical clearing times of bolted faults in our simulator (bisection on whole steps); longer
faults lose synchronism without control. The search stops at its longest duration: a time
given as "or more" is that bound, not a loss of synchronism.

#let cct-cell(r) = if float(r.cct_s) >= float(r.max_s) - 1e-9 [#num(r.cct_s) or more] else [#num(r.cct_s)]
#table(
  columns: (auto, auto, auto),
  stroke: 0.4pt,
  [*fault bus*], [*with A/C motor models (s)*], [*motors as static loads (s)*],
  ..cct.filter(r => is-yes(r.motors)).map(r => ([#r.bus], cct-cell(r),
    cct-cell(cct.find(q => q.bus == r.bus and not is-yes(q.motors))))).flatten(),
)

== Sensitivity to the modelling choices

Each variant changes one documented modelling choice of this configuration
(`safeshed.settings.sensitivity.VARIANTS`) and reruns the evaluation faults: no control, the
critical clearing time (up to #seconds(C.sensitivity.cct_max_s)), the #name("max_shed") and
#if C.sensitivity.feasibility [the search above] else [no search (`sensitivity.feasibility` is off)].
A margin is the worst margin to the envelope in pu (at or above zero: met); "--", a run that
failed.

// a one-at-a-time table holds the search's columns
#let searched(rows) = rows.len() > 0 and "feasible" in rows.at(0)
#let has-search = searched(sens)
#let variant-names = sens.map(r => r.variant).dedup()
#table(
  columns: (auto, 1fr),
  stroke: 0.4pt,
  [*variant*], [*what it changes*],
  ..variant-names.map(v => ([#raw(v)], [#sens.find(r => r.variant == v).description])).flatten(),
)

// A case's one-at-a-time table.
#let sens-table(rows) = {
  let search = searched(rows)
  table(
    columns: (auto, auto, auto, auto, auto, auto, auto),
    stroke: 0.4pt,
    [*variant*], [*fault bus*], [*no control: margin (pu)*], [*CCT (s)*],
    [*#name("max_shed"): margin (pu)*], [*search: feasible*], [*least MW found*],
    ..rows.map(r => ([#raw(r.variant)], [#r.bus], [#num(r.no_control_margin_pu, digits: 4)],
      [#num(r.cct_s)#if is-yes(r.cct_at_least) [ or more]], [#num(r.max_shed_margin_pu, digits: 4)],
      [#if search [#yes(r.feasible)] else [--]], [#if search [#num(r.least_shed_mw, digits: 1)] else [--]])).flatten(),
  )
}
#sens-table(sens)

#figure(image(fig("sensitivity"), width: 100%),
  caption: [Sensitivity of the evaluation faults to the modelling choices: per variant, the
  margin of the #name("max_shed") to the envelope in pu (a marker per evaluation fault; the
  zero line is the envelope, at or above it: met), ringed where the search of the action
  space found a schedule that meets the envelope. A variant without a marker failed to
  simulate.])

#if CP != none [
  The variants of #cases.at(1).label (its own configuration's list, `docs/cases.md`), on its
  own run:
  #sens-table(cases.at(1).sens)
]

// Reachable under a row: the most shedding allowed meets the envelope, or the search finds a
// schedule that does.
#let reaches(r) = (value(r.max_shed_margin_pu) != none and value(r.max_shed_margin_pu) >= 0) or (has-search and is-yes(r.feasible))
#let first-default = sens.find(r => int(r.bus) == first-bus and r.variant == "default")
#let first-variants = sens.filter(r => int(r.bus) == first-bus and r.variant != "default")
#let reachable = first-variants.filter(reaches)
#let c2 = S.claims.find(c => c.id == "C2")
#let c2-bus = if c2 == none { first-bus } else { c2.bus }
*Does a modelling choice make the bus-#first-bus envelope reachable?* Rule: a variant does
when, on the evaluation fault at bus #first-bus, the #name("max_shed") meets the envelope
(margin at or above zero) or the search finds a schedule that does.
#if first-default == none [The default was not run on this fault.] else if reaches(first-default) [
  By default it is reachable.
  #let lost = first-variants.filter(r => not reaches(r))
  #if lost.len() == 0 [It stays reachable under each of the #plural(first-variants.len(), "other variant"), one at a time.] else [
    #list-of(lost.map(r => raw(r.variant))) #if lost.len() == 1 [takes] else [take] it away, one at a time.]
] else if reachable.len() == 0 [
  By default it is not, and no other variant of the #first-variants.len() tried makes it
  reachable, one at a time: under every choice alone, the bus-#first-bus envelope stays out
  of reach of the schedules the search tries#if c2 != none [, so C2's verdict there
  (#c2.verdict) says little about learning].
] else [
  By default it is not;
  #list-of(reachable.map(r => raw(r.variant))) #if reachable.len() == 1 [makes] else [make]
  it reachable: under #if reachable.len() == 1 [it] else [them] some policy with the paper's
  actions can meet the bus-#first-bus envelope, and C2 (#if c2 != none [here #c2.verdict]
  else [not judged]) would test the learning.
]

== Pairs of modelling choices <pairs>

Two choices can change together what neither changes alone. The pairwise study reruns the
evaluation faults under every pair of the variants above that set no configuration key in
common (`sensitivity.pairs`), both choices at once. A pair _interacts_ on a fault when a
verdict under the pair differs from the default's although under each of its two choices
alone it is the default's (`safeshed.eval.sensitivity.interacting_pairs`). The verdicts are
the search's (feasible) and the #name("max_shed")'s (meets the envelope).

// The evaluation fault's row of a case's feasibility table.
#let eval-feas(k, bus) = {
  let fault = eval-faults.find(f => f.bus == bus)
  k.feas.find(r => int(r.bus) == bus and r.fault_set.contains("evaluation") and (
    fault == none or calc.abs(float(r.duration_s) - fault.duration_s) < 1e-9))
}
// The one-at-a-time variants that change a fault's yes/no `column` from the default's;
// none when the table lacks it (no search).
#let alone-changes(k, bus, column) = {
  let rows = k.sens.filter(r => int(r.bus) == bus)
  let base = rows.find(r => r.variant == "default")
  if base == none or column not in base { none } else {
    rows.filter(r => r.variant != "default" and r.at(column) != "" and r.at(column) != base.at(column))
  }
}
#let alone-default(k, bus, column) = {
  let base = k.sens.find(r => int(r.bus) == bus and r.variant == "default")
  if base == none { none } else { base.at(column, default: none) }
}
// The pairs that change it though neither choice alone does (interacting_pairs' rows, from
// inputs.json); none when the pairs were not run or hold no such verdict.
#let pair-changes(k, bus, column) = {
  if k.pairs == none { none } else {
    let found = k.pairs.interactions.at(column, default: none)
    if found == none { none } else { found.filter(r => r.bus == bus) }
  }
}
#let pair-name(r) = [#raw(r.variant_a) + #raw(r.variant_b)]
#let verdict-name(column) = if column == "feasible" [search: feasible] else [#name("max_shed"): meets the envelope]
#let interaction-columns = ("feasible", "max_shed_envelope_met")

#for k in cases [
  #let n = if k.pairs == none { 0 } else { k.pairs.pairs_run }
  On #k.label, #if n == 0 [no pair was run (`sensitivity.pairs` off, or no two variants pair).] else [#plural(n, "pair") of choices #if n == 1 [was] else [were] run on #plural(eval-faults.len(), "evaluation fault").]
]

#table(
  columns: (auto, auto, auto, auto, 1fr),
  stroke: 0.4pt,
  [*case*], [*fault bus*], [*verdict*], [*default*], [*pairs that change it (the pair's verdict) though neither choice alone does*],
  ..cases.map(k => eval-faults.map(f => interaction-columns.map(column => {
    let found = pair-changes(k, f.bus, column)
    ([#k.label], [#f.bus], [#verdict-name(column)], [#yes(alone-default(k, f.bus, column))],
     [#if found == none [not run] else if found.len() == 0 [none] else [#list-of(found.map(r => [#pair-name(r) (#yes(r.value))]))]])
  }))).flatten(),
)

*What the pairs mean for C2.*
#for k in cases [
  #let f = eval-feas(k, c2-bus)
  #let singles = alone-changes(k, c2-bus, "feasible")
  #let together = pair-changes(k, c2-bus, "feasible")
  #let to-yes(rows) = if rows == none { () } else { rows.filter(r => is-yes(r.at("value", default: r.at("feasible", default: none)))) }
  #let to-no(rows) = if rows == none { () } else { rows.filter(r => not is-yes(r.at("value", default: r.at("feasible", default: none)))) }
  #if f == none [
    On #k.label, the search did not run on the bus-#c2-bus evaluation fault.
  ] else if not is-yes(f.feasible) [
    On #k.label, the search finds no schedule that meets the bus-#c2-bus envelope.
    #if together == none [The pairs were not searched, so whether two choices together make it reachable is open.] else if to-yes(together).len() == 0 and to-yes(singles).len() == 0 [
      Neither one choice nor any pair of them makes it reachable: under every modelling
      choice we tried, C2's fault stays out of reach of the schedules searched, and its
      verdict says little about learning.
    ] else if to-yes(together).len() == 0 [
      No pair makes it reachable that its choices alone do not:
      only #list-of(to-yes(singles).map(r => raw(r.variant))) #if to-yes(singles).len() == 1 [does] else [do], one at a time.
    ] else [
      #list-of(to-yes(together).map(pair-name)) #if to-yes(together).len() == 1 [makes] else [make] it reachable
      though neither choice alone does: under #if to-yes(together).len() == 1 [that pair] else [those pairs] C2
      could hold, so the two choices together decide whether C2 tests the learning.
    ]
  ] else [
    On #k.label, some allowed shedding (the least found: #num(f.least_shed_mw, digits: 1) MW)
    meets the bus-#c2-bus envelope, so C2 tests the learning.
    #if together != none and to-no(together).len() > 0 [
      #list-of(to-no(together).map(pair-name)) #if to-no(together).len() == 1 [takes] else [take] that
      away though neither choice alone does: the test rests on those choices.
    ] else if together != none [No pair of choices takes that away that its choices alone do not.]
  ]
]

= What each verdict says <discussion>

Per claim and case: its verdict and interval, what the search of the action space says about
the claim's fault (@sensitivity), which modelling choices change that (one at a time, and
in pairs though neither alone, @pairs), and what a reader should conclude.

#let discuss(c, k) = {
  let claim = k.S.claims.find(x => x.id == c.id)
  if claim == none { return [#k.label has no verdict on #c.id.] }
  let f = eval-feas(k, claim.bus)
  let meets = claim.paper_envelope_met
  let v = claim.verdict
  let feasible = f != none and is-yes(f.feasible)
  let singles = alone-changes(k, claim.bus, "feasible")
  let together = pair-changes(k, claim.bus, "feasible")
  // the method's runs on the claim's fault over seeds, and those that meet the whole envelope
  let stat = k.S.seed_statistics.find(r => r.controller == claim.method and r.bus == claim.bus)
  let met-runs = if stat == none { 0 } else { int(stat.envelope_met_runs) }
  let reached = feasible or met-runs > 0
  // the statements that fail in most seeds: what decides a verdict other than reproduced
  let failing = claim.statements.filter(st => 2 * st.seeds_agreeing < claim.seeds)
  [*On #k.label:* *#v*, #claim.seeds_agreeing of #claim.seeds seeds agree (#pct(k.S.confidence)
   Clopper-Pearson interval of the agreeing fraction: #span(claim.fraction_low, claim.fraction_high))#if stat != none [;
   #name(claim.method) meets the whole envelope in #met-runs of its #plural(int(stat.runs), "run")].]
  [ ]
  if v != "reproduced" and failing.len() > 0 [
    #if failing.len() == 1 [The statement that fails] else [The statements that fail] in most seeds:
    #list-of(failing.map(st => [#if st.bus == none [the whole envelope] else [bus #st.bus, #st.window]
      (the paper: #if st.paper_met [met] else [missed]\; agreeing in #st.seeds_agreeing of #claim.seeds seeds)])).
  ]
  [ ]
  if f == none [The search did not run on this fault.] else if not feasible [
    The search finds no schedule that meets the envelope on this fault (best min $f$
    #num(f.best_min_f))#if met-runs > 0 [, yet #met-runs of the method's runs #if met-runs == 1 [meets] else [meet] it: the
    search misses schedules a policy finds, and the envelope is within reach] else [: it is
    likely out of reach of the paper's actions#if meets [, and the claim with it] else [, so
    a miss says little about the method's learning]].
  ] else [
    Some allowed shedding meets it (the least found: #num(f.least_shed_mw, digits: 1) MW)#if meets {
      if v == "reproduced" [, and the policy learned to.] else if v == "not reproduced" [, so
      the policy failed to learn what is reachable.] else [; the seeds do not decide whether
      the policy learns it.]
    } else {
      if v == "reproduced" [, so the miss is the method's own.] else if v == "not reproduced" [;
      the method's runs do not miss the envelope as the paper says they do.] else [; the seeds
      do not decide whether the method misses it as the paper says.]
    }
  ]
  [ ]
  if singles == none [The sensitivity study did not search this fault.] else if singles.len() == 0 [
    No modelling choice alone changes its feasibility.
  ] else [
    #list-of(singles.map(r => [#raw(r.variant) (#yes(r.feasible))])) #if singles.len() == 1 [changes] else [change]
    its feasibility alone.
  ]
  [ ]
  if together == none [No pair of choices was searched on it.] else if together.len() == 0 [
    No pair changes it that neither choice alone changes.
  ] else [
    #list-of(together.map(r => [#pair-name(r) (#yes(r.value))])) #if together.len() == 1 [changes] else [change]
    it though neither choice alone does.
  ]
  [ ]
  let movers = (if singles == none { () } else { singles.map(r => raw(r.variant)) }) + (if together == none { () } else { together.map(pair-name) })
  [_To conclude:_ ]
  if f == none [the verdict stands alone.] else if meets and not reached [
    on #k.label this claim is decided by the model rather than by the learning#if movers.len() > 0 [; under #list-of(movers) it would test the learning].
  ] else if not meets and not reached [
    on #k.label no schedule tried meets the envelope, so this claim hardly tests the
    method#if v == "not reproduced" [; its statements, about particular buses and windows,
    can still fail, as here] else if v == "inconclusive" [; the seeds do not decide its
    statements].
  ] else if v == "reproduced" [the claim is reproduced on #k.label, and it tests the method.] else if meets and v == "not reproduced" [
    on #k.label the claim fails on the learning: the envelope is within reach, and the method does not reach it in most seeds.
  ] else if v == "not reproduced" and not meets and stat != none and 2 * met-runs > int(stat.runs) [
    on #k.label the method meets, in most seeds, the whole envelope the paper says it misses.
  ] else if v == "not reproduced" [
    on #k.label the method meets, in most seeds, some of what the paper says it misses.
  ] else [more seeds would decide it.]
}

#for c in S.claims [
  *#c.id* (#c.short).
  #for k in cases [#discuss(c, k) #parbreak()]
]

= What safe ARS learns

#for m in safe-methods [
  #let runs = method-seeds(m)
  #let pinned = runs.filter(r => r.final_lambda >= lambda-max(m))
  #let only-feasible = C.methods.at(m).at("tasks", default: none) == "feasible"
  *#name(m)* (#if rule-of(m) == "heuristic" [heuristic rule] else [dual rule, $eta$ = #C.ars.lambda_step]).
  In #pinned.len() of its #plural(runs.len(), "training"), $lambda$ ended at its upper bound
  #lambda-max(m)#if pinned.len() > 0 [, with #span(calc.min(..pinned.map(r => r.final_violation_fraction)), calc.max(..pinned.map(r => r.final_violation_fraction))) of the last iteration's rollouts violating safety].
  #if pinned.len() > 0 {
    if rule-of(m) == "heuristic" [
      The heuristic rule doubles $lambda$ after each iteration with a violating rollout, and
      the safety term then outweighs the rest of the reward.
      #if not only-feasible and training-ok.len() < training-feas.len() [While some training
      task cannot be made safe (the search makes #training-ok.len() of
      #training-feas.len() safe), every iteration has one.] else [Every task it trains on can
      be made safe by the search, so the violations that hold $lambda$ there are those of its
      candidates, not of the tasks.]
    ] else [
      While the mean safety value of an iteration stays negative, the dual rule raises
      $lambda$ by $eta$ times its magnitude each iteration until the bound.
    ]
  }
  #for f in eval-faults {
    let learned = S.seed_statistics.find(r => r.controller == m and r.bus == f.bus)
    let most = on-eval(S.baselines.max_shed, f.bus, f.duration_s)
    let relay = on-eval(S.baselines.uvls, f.bus, f.duration_s)
    if learned != none and most != none and relay != none [
      On the fault at bus #f.bus it sheds #num(learned.shed_mw_mean, digits: 1) MW on
      average (#pct(learned.shed_mw_mean / most.shed_mw) of the #num(most.shed_mw, digits: 1) MW
      of the #name("max_shed"), which is all the controllable load) and meets the envelope in
      #learned.envelope_met_runs of #plural(learned.runs, "run")\; #name("uvls") sheds
      #num(relay.shed_mw, digits: 1) MW and #if relay.envelope_met [meets] else [misses] it.
    ]
  }
  #let grid = S.generalisation.filter(r => r.controller == m and r.duration_s != "all")
  #if grid.len() > 0 [
    Over the generalisation grid it sheds on average
    #grid.map(r => num(r.shed_mw_mean, digits: 0) + " MW on " + seconds(r.duration_s) + " faults").join(", "),
    where #name("no_control") meets the envelope on
    #S.generalisation.filter(r => r.controller == "no_control" and r.duration_s != "all").map(r => pct(r.envelope_met_fraction) + " of the " + seconds(r.duration_s) + " faults").join(", ").
  ]
  #parbreak()
]

#let variants = C.trained_methods.filter(m => C.methods.at(m).at("tasks", default: none) == "feasible" or "environment" in C.methods.at(m))
#if variants.len() == 0 [
  This run trains no variant of safe ARS on only the feasible training tasks or with an
  environment of its own.
] else [
  Variants of the method, each with its seed statistics on the evaluation faults:
  #table(
    columns: (auto, 1fr, auto, auto, auto, auto, auto),
    stroke: 0.4pt,
    [*method*], [*what it changes*], [*fault bus*], [*runs meeting the envelope*], [*its safe claim (seeds agreeing, verdict)*], [*shed (MW), mean*], [*final $lambda$*],
    ..variants.map(m => {
      let entry = C.methods.at(m)
      let what = ()
      if entry.at("tasks", default: none) == "feasible" { what.push("trained only on the training tasks the search finds feasible") }
      if "environment" in entry { what.push("environment: " + entry.environment.pairs().map(((k, v)) => k + " = " + str(v)).join(", ")) }
      let lambdas = method-seeds(m).map(r => r.final_lambda)
      // the claims of the safe method judged on this variant's runs (summary: methods)
      let judged = S.methods.at(m).safe_claims
      S.seed_statistics.filter(r => r.controller == m).map(r => {
        let own = if judged == none { none } else { judged.find(x => x.bus == r.bus) }
        ([#name(m)], [#what.join("; ")], [#r.bus],
        [#r.envelope_met_runs of #r.runs (#span(r.fraction_low, r.fraction_high))],
        [#if own == none [--] else [#own.id: #own.seeds_agreeing of #own.seeds, #own.verdict]],
        [#num(r.shed_mw_mean, digits: 1)],
        [#if lambdas.len() > 0 [#span(calc.min(..lambdas), calc.max(..lambdas), f: x => num(x, digits: 3))] else [--]])
      })
    }).flatten().flatten(),
  )
]

= Conclusion

#let most-first = on-eval(S.baselines.max_shed, first-bus, eval-faults.at(0).duration_s)
#let pinned-all = S.training.filter(r => safe-methods.contains(r.method) and r.final_lambda >= lambda-max(r.method))
#let safe-first = S.seed_statistics.find(r => r.controller == safe and r.bus == first-bus)
Our verdicts: #verdicts. On the fault at bus #first-bus, the #name("max_shed")
#if most-first.envelope_met [meets] else [misses] the envelope (margin
#num(margin(most-first), digits: 4) pu).
#for k in cases [
  #let f = eval-feas(k, c2-bus)
  #let c2k = k.S.claims.find(x => x.id == "C2")
  #let singles = alone-changes(k, c2-bus, "feasible")
  #let together = pair-changes(k, c2-bus, "feasible")
  On #k.label, the search #if f == none [did not run on the bus-#c2-bus fault] else if is-yes(f.feasible) [finds a schedule that meets the bus-#c2-bus envelope] else [finds no schedule that meets the bus-#c2-bus envelope]#if singles == none [, single choices were not searched] else if singles.len() > 0 [, #list-of(singles.map(r => raw(r.variant))) alone #if singles.len() == 1 [changes] else [change] that] else [, no choice alone changes that]#if together == none [, pairs were not searched] else if together.len() > 0 [, #list-of(together.map(pair-name)) #if together.len() == 1 [changes] else [change] it together though neither alone does] else [, no pair changes it that its choices alone do not]#if c2k != none [; C2 is #c2k.verdict there (#c2k.seeds_agreeing of #c2k.seeds)].
]
Of the #plural(training-feas.len(), "training task"), the search makes #training-ok.len() safe;
in #pinned-all.len() of the #plural(S.training.filter(r => safe-methods.contains(r.method)).len(), "safe training"),
$lambda$ ends at its upper bound#if safe-first != none [, and #name(safe) sheds
#num(safe-first.shed_mw_mean, digits: 1) MW on average on the bus-#first-bus fault,
#pct(safe-first.shed_mw_mean / controllable) of the controllable load].

= How to reproduce

```
pip install -e ".[test]"
snakemake --cores 2                 # everything, this document included
pytest
```

The configuration is `config/config.yaml` (explained in `config/README.md`). Every file this
document reads, with the trained policies, is committed in `paper/data/`; the figures are in
`figures/`, with `figures/MANIFEST.json` recording the commit, the configuration, the
package versions, the processor and the jobs' times. Bit for bit, the numbers depend on the
platform only (`docs/reproducibility.md`); elsewhere training turns a last-bit difference
into other policies from the same seeds, to be compared over seeds by the intervals above.

#bibliography("references.yml", title: "References")

#pagebreak()
#heading(numbering: none)[Appendix: every setting of this run]

The whole configuration the workflow ran with, flattened; `config/README.md` explains each
key, `config/case/ieee39/README.md` the origin of the case data.

#let flatten-config(value, prefix) = {
  if type(value) == dictionary {
    value.pairs().map(((k, v)) => flatten-config(v, if prefix == "" { k } else { prefix + "." + k })).flatten()
  } else if type(value) == array and value.len() > 0 and type(value.at(0)) == dictionary {
    value.enumerate().map(((i, v)) => flatten-config(v, prefix + "[" + str(i) + "]")).flatten()
  } else {
    (prefix, if type(value) == str { value } else if type(value) == array { "[" + value.map(repr).join(", ") + "]" } else { repr(value) })
  }
}
#table(
  columns: (auto, 1fr),
  stroke: 0.4pt,
  [*key*], [*value*],
  ..flatten-config(C, "").map(x => raw(x)),
)
