"""The ``sensitivity`` section and the variants of the sensitivity study, which
safeshed.eval.sensitivity runs: each changes one documented modelling choice of the
configuration, its ``override`` merged over the run's configuration key by key.

The variants, one choice at a time against the configuration they are merged over:

- ``swing_torque``: the machines' swing equation in ANDES's torque form instead of the power
  form of PSS/E and GridPACK.
- ``motor_share_0.43``: GridPACK's default A/C motor share instead of the authors' 0.40.
- ``motor_share_0.172``: GridPACK's motor sizing on this case's records: GridPACK's ACMTBLU1
  takes ``acload_perc`` = 0.43 of the record it sits on (acmotor.cpp), here record '2', 40 %
  of the bus, so a motor of 0.43 x 0.40 = 17.2 % of the bus's P; the rest of the bus is
  constant impedance, as GridPACK's static remainder (config/case/gridpack39/README.md).
- ``motor_logic_per_step``: the A/C motors' discrete logic once per step, after it (PSS/E,
  GridPACK), instead of within the step.
- ``q0_rule_b``: the motors' reactive base at the power-flow voltage (GridPACK) instead of
  CompPF held at 1 pu.
- ``contactor_gridpack``: GridPACK's contactor rule on recovery (its dropout ramp applies
  while the voltage rises too, reconnecting motors before the reclose ramp) instead of the
  WECC description's (``simulation.contactor_rule``, docs/models.md 6.7).
- ``motor_thermal_gridpack``: GridPACK's thermal protection of the motors (a running part A
  heats with the last step's power over the present voltage, so a bolted fault trips it as
  it stalls; ``simulation.motor_thermal``, docs/models.md 6.6) instead of the WECC
  description's.
- ``fault_x_*``: the fault's reactance. The default 1e-6 pu is bolted. GridPACK's full-Y
  dynamic simulation (dsf_components.cpp, mode ``onFY``) adds -j1e5 pu to the faulted bus's
  diagonal, a fault reactance of 1e-5 pu, up to commit 83617924 (2023-03-08), and -j1e9 pu
  (1e-9 pu) since: both are bolted faults too, so 1e-9 and 1e-5 pu bracket the anchor. Above
  it the sweep goes by decades and then in steps to 0.1 pu (1e-3, 1e-2, 0.02, 0.05, 0.1), on
  the system base of 100 MVA: at 0.1 pu a 345-kV bus keeps a sizeable part of its voltage
  during the fault, so the sweep reaches a fault mild enough that the results change (no
  control meeting the envelope, the critical clearing time growing); the table shows where.
- ``static_zp``, ``static_zip``: the static loads as a mix (ours; the default is all
  constant impedance) for both P and Q: ``static_zp`` 30 % constant power and 70 % constant
  impedance; ``static_zip`` 30 % constant current, 30 % constant power and 40 % constant
  impedance, an even split. The constant-power and constant-current parts turn into
  impedance below ``simulation.static_load.impedance_below_pu`` as in PSS/E.
- ``gen31_restored``: generator 31 with the IEEET1 exciter and TGOV1 governor that the
  authors' case file comments out (``case.restore_commented_out``).
- ``control_step_0.05``: 0.05-s control steps instead of 0.1 s, with 0.01-s samples (a
  control step must be a whole number of samples). It acts only on the controlled runs
  (``max_shed``, the feasibility search): its no-control and critical-clearing columns repeat
  the default's, a check that the override reaches nothing else.

Pairs (issue 24 part 2; ``sensitivity.pairs``): two choices harmless alone may matter
together, so the study also runs every pair of the configured variants but ``default`` whose
overrides set no key in common (``variant_pairs``): two fault reactances, two motor shares or
the two static-load mixes set the same key, so they are alternatives, not a pair.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from safeshed.errors import InputError


@dataclass(frozen=True)
class Variant:
    """One modelling choice: its name (the ``variant`` column), what it is, and the
    configuration keys it sets (merged over the configuration, key by key)."""

    name: str
    description: str
    override: dict = field(default_factory=dict)


def _fault_x(x_pu: float, why: str) -> Variant:
    text = f"{x_pu:g}".replace("e-0", "e-")
    return Variant(f"fault_x_{text}", f"fault reactance {text} pu ({why})",
                   {"simulation": {"fault": {"x_pu": x_pu}}})


VARIANTS: tuple[Variant, ...] = (
    Variant("default", "the configuration as it is"),
    Variant("swing_torque", "swing equation in torque form (ANDES)",
            {"simulation": {"swing_equation": "torque"}}),
    Variant("motor_share_0.43", "A/C motor share 0.43 (GridPACK's default)",
            {"case": {"motor_share": 0.43}}),
    Variant("motor_share_0.172",
            "A/C motor of 0.43 of record '2': 17.2 % of the bus (GridPACK's sizing)",
            {"case": {"motor_share": 0.172}}),
    Variant("motor_logic_per_step", "motor logic once per step (PSS/E, GridPACK)",
            {"simulation": {"motor_logic": "per_step"}}),
    Variant("q0_rule_b", "motor reactive base: q0 rule b (GridPACK)",
            {"simulation": {"q0_rule": "b"}}),
    Variant("contactor_gridpack", "motor contactor: GridPACK's rule on recovery",
            {"simulation": {"contactor_rule": "gridpack"}}),
    Variant("motor_thermal_gridpack", "motor thermal protection: GridPACK's",
            {"simulation": {"motor_thermal": "gridpack"}}),
    _fault_x(1e-9, "GridPACK onFY since commit 83617924"),
    _fault_x(1e-5, "GridPACK onFY up to commit 83617924"),
    _fault_x(1e-3, "sweep above GridPACK's"),
    _fault_x(1e-2, "sweep above GridPACK's"),
    _fault_x(0.02, "sweep above GridPACK's"),
    _fault_x(0.05, "sweep above GridPACK's"),
    _fault_x(0.1, "sweep above GridPACK's"),
    Variant("static_zp", "static loads 70 % Z, 30 % P (P and Q)",
            {"simulation": {"static_load": {"p_power": 0.3, "q_power": 0.3}}}),
    Variant("static_zip", "static loads 40 % Z, 30 % I, 30 % P (P and Q)",
            {"simulation": {"static_load": {"p_current": 0.3, "p_power": 0.3,
                                            "q_current": 0.3, "q_power": 0.3}}}),
    Variant("gen31_restored", "generator 31 with its commented-out IEEET1 and TGOV1",
            {"case": {"restore_commented_out": True}}),
    Variant("control_step_0.05", "0.05-s control steps (0.01-s samples)",
            {"environment": {"control_step_s": 0.05, "sample_s": 0.01}}),
)


@dataclass(frozen=True)
class SensitivitySettings:
    """The ``sensitivity`` section: which variants, the longest fault duration the critical
    clearing time's bisection tries, and whether the feasibility search runs."""

    variants: tuple[str, ...]
    cct_max_s: float
    feasibility: bool
    pairs: bool

    @classmethod
    def from_section(cls, section: dict) -> SensitivitySettings:
        """The section, which the schema checked key by key (safeshed.config, the one
        caller); here the variants' names."""
        known = [v.name for v in VARIANTS]
        names = section["variants"]
        if names == "all":
            names = known
        for name in names:
            if name not in known:
                raise InputError(f"is not a variant of safeshed.settings.sensitivity; use 'all' "
                                 f"or some of {known}", field="sensitivity.variants",
                                 value=name)
        return cls(tuple(names), float(section["cct_max_s"]), bool(section["feasibility"]),
                   bool(section["pairs"]))


def variant_of(name: str) -> Variant:
    return next(v for v in VARIANTS if v.name == name)


def restores_commented_out(names: tuple[str, ...]) -> bool:
    """Whether a variant of ``names`` adds the records the case file comments out
    (``case.restore_commented_out``), so that the study reads those tables too (the
    workflow's sensitivity rule; a case without them lists variants without such one)."""
    return any(variant_of(name).override.get("case", {}).get("restore_commented_out", False)
               for name in names)


def _leaf_keys(override: dict, prefix: tuple[str, ...] = ()) -> set[tuple[str, ...]]:
    """The configuration keys an override sets, as paths."""
    keys: set[tuple[str, ...]] = set()
    for key, value in override.items():
        path = (*prefix, key)
        keys |= _leaf_keys(value, path) if isinstance(value, dict) else {path}
    return keys


def variant_pairs(names: tuple[str, ...]) -> tuple[tuple[Variant, Variant], ...]:
    """Every pair of the variants ``names`` but ``default``, in the order of ``names``, whose
    overrides set no key in common (those are alternatives of one choice)."""
    variants = [variant_of(name) for name in names if name != "default"]
    return tuple((a, b) for i, a in enumerate(variants) for b in variants[i + 1:]
                 if not _leaf_keys(a.override) & _leaf_keys(b.override))
