"""Run an exported case in ANDES (an independent simulator) as a peer check of safeshed.

ANDES is an optional extra: it is imported inside the functions here, never at module
import, and nothing else in safeshed needs it. The exported case is meant to be run with
the motors as static loads (``write_dyr(..., motors_as_static=True)``); ANDES has no
ACMTBLU1 model and ignores a USRLOD record with a warning, leaving the motor record an
ordinary load.

Settings that make ANDES match safeshed's conventions (each is set explicitly here, as
ANDES's defaults differ or are not guaranteed):

* Loads in dynamics: ANDES converts each PQ load at t = 0 into a mix of constant power,
  current and impedance; here ``p2p = p2i = 0, p2z = 1`` and ``q2q = q2i = 0, q2z = 1``
  (constant impedance, as safeshed's static loads), and ``pq2z = 0`` so the power flow
  keeps constant power at any voltage (ANDES's default turns a load whose voltage leaves
  [0.8, 1.2] pu into an impedance during the power flow).
* Step: trapezoidal rule, ``fixt = 1``, ``shrinkt = 0``, ``tstep = step_s``. With these
  alone ANDES still (a) shrinks the step below ``tstep`` whenever its Newton loop needs 7
  or more iterations (with ``fixt`` its niter heuristic is clamped only from above), and
  (b) adds steps 1e-4 s before and after each event time, which shifts the whole grid
  after the fault by 1e-4 s. With ``strict_grid=True`` (default) the step is the grid:
  every multiple of ``step_s`` is a stored time and no step shrinks; a step that does not
  converge ends the run (``completed`` False). The 1e-4 s sub-steps at events are kept
  (``event_substeps=True``, default) because ANDES starts the step after an event from
  the pre-event derivatives (it does not re-solve the network at t+): the short sub-step
  makes that error negligible, while without sub-steps it is a first-order error of the
  step after each event (bus-7 minimum 0.2970 pu at 1/240 s against 0.2959 pu).
* ``criteria = 0`` unless ``stop_on_instability``: ANDES would otherwise stop the run once
  the rotor angles spread more than 180 degrees.
"""

from __future__ import annotations

import logging
import math
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

_LOAD_OPTIONS = (
    "PQ.pq2z=0",
    "PQ.p2p=0", "PQ.p2i=0", "PQ.p2z=1",
    "PQ.q2q=0", "PQ.q2i=0", "PQ.q2z=1",
)


def _import_andes():
    try:
        import andes  # noqa: PLC0415 (optional extra, imported on use)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("ANDES is not installed; `pip install andes==2.0.0` to use "
                          "safeshed.export.andes_run") from exc
    return andes


def _load(raw_path: str | Path, dyr_path: str | Path | None, *, numba: bool,
          fault: dict | None = None, quiet: bool = True, correct_governor_bases: bool = True):
    """An ANDES System of the exported case, set up (with the fault added, if any)."""
    andes = _import_andes()
    options = list(_LOAD_OPTIONS)
    if numba:
        options.append("Runtime.numba=1")
    logger = logging.getLogger("andes")
    level = logger.level
    if quiet:
        logger.setLevel(logging.WARNING)
    try:
        kwargs: dict[str, Any] = dict(setup=False, no_output=True, default_config=True,
                                      config_option=options)
        if dyr_path is not None:
            kwargs["addfile"] = str(dyr_path)
        ss = andes.load(str(raw_path), **kwargs)
        if ss is None:
            raise RuntimeError(f"ANDES could not read {raw_path}")
        if fault is not None:
            ss.add("Fault", fault)
        if correct_governor_bases:
            # ANDES 2.0 converts governor parameters from MBASE to the system base only when
            # flagged as powers; it misses IEEEG1's rate limits (governor/ieeeg1.py, UO, UC)
            # and IEESGO's gain (governor/ieesgo.py, K1), which PSS/E gives on MBASE like the
            # rest (PMAX, PMIN and IEEEG1's K are converted).
            for param in (ss.IEEEG1.UO, ss.IEEEG1.UC, ss.IEESGO.K1):
                param.property["power"] = True
        ss.setup()
        if "USRLOD" in getattr(ss, "dyr_dict", {}):
            warnings.warn("ANDES has no ACMTBLU1 model and dropped the USRLOD records: the "
                          "motor load records run as ordinary (constant-impedance) loads",
                          stacklevel=3)
    finally:
        logger.setLevel(level)
    pq = ss.PQ.config
    settings = dict(pq2z=pq.pq2z, p2p=pq.p2p, p2i=pq.p2i, p2z=pq.p2z, q2q=pq.q2q,
                    q2i=pq.q2i, q2z=pq.q2z)
    expected = dict(pq2z=0, p2p=0, p2i=0, p2z=1, q2q=0, q2i=0, q2z=1)
    if any(float(settings[k]) != float(v) for k, v in expected.items()):
        raise RuntimeError(f"ANDES PQ settings not applied: {settings}")
    if ss.PQ.n and bool(ss.PQ.vcmp.enable):
        raise RuntimeError("ANDES PQ voltage-limit conversion (pq2z) is still enabled")
    return ss


def _power_flow(ss, *, tol: float) -> dict:
    ss.PFlow.config.tol = tol
    ss.PFlow.run()
    if not ss.PFlow.converged:
        raise RuntimeError("ANDES power flow did not converge")
    bus = np.array([int(b) for b in ss.Bus.idx.v], dtype=np.int64)
    v = np.array(ss.Bus.v.v, dtype=float)
    a = np.array(ss.Bus.a.v, dtype=float)
    v_raw = np.array(ss.Bus.v0.v, dtype=float)  # the stored (safeshed) solution
    a_raw = np.array(ss.Bus.a0.v, dtype=float)
    return {
        "bus": bus,
        "v_pu": v,
        "angle_deg": np.degrees(a),
        "iterations": int(ss.PFlow.niter),
        "max_dv_pu": float(np.max(np.abs(v - v_raw))),
        "max_dangle_deg": float(np.max(np.abs(np.degrees(a - a_raw)))),
    }


def andes_power_flow(raw_path: str | Path, dyr_path: str | Path | None = None, *,
                     tol: float = 1e-12) -> dict:
    """ANDES's power flow of an exported RAW file.

    Returns bus numbers, voltage magnitudes (pu) and angles (deg), the iteration count, and
    the largest differences from the voltages stored in the RAW file (safeshed's
    solution): ``max_dv_pu`` and ``max_dangle_deg``.
    """
    ss = _load(raw_path, dyr_path, numba=False)
    return _power_flow(ss, tol=tol)


def run_andes(raw_path: str | Path, dyr_path: str | Path, *, fault_bus: int,
              fault_start_s: float, fault_duration_s: float, fault_x_pu: float,
              horizon_s: float, step_s: float, strict_grid: bool = True,
              event_substeps: bool = True, newton_tol: float = 1e-6,
              stop_on_instability: bool = False,
              pf_tol_pu: float | None = 1e-6, pf_tol_deg: float | None = 1e-4,
              fault_restore: bool = True, numba: bool = False,
              correct_governor_bases: bool = True) -> dict:
    """Three-phase bus fault in ANDES on an exported case (motors as static loads).

    The fault is ANDES's ``Fault`` model: a shunt ``rf + j xf`` (system pu, ``rf = 0``,
    ``xf = fault_x_pu``) at ``fault_bus`` from ``fault_start_s`` to ``fault_start_s +
    fault_duration_s``. The power flow is checked against the voltages stored in the RAW
    file first (a ``RuntimeError`` if it differs by more than ``pf_tol_pu`` /
    ``pf_tol_deg``; ``None`` skips the check).

    ``fault_restore`` is ANDES's ``Fault.config.restore`` (its default, on): at clearing,
    Newton starts from the pre-fault algebraic values instead of the faulted ones. It only
    changes the starting guess, and it is needed: off, the clearing step of the 0.15 s
    bus-4 fault goes to a wrong solution and the run stops. On, a fault that leaves the
    rotors far apart (bus 7, 0.28 s) can stop at the clearing step rather than at the loss
    of synchronism that follows it. ``newton_tol`` is ANDES's ``TDS.config.tol`` (its
    default 1e-4 is loose for a comparison). ``numba`` compiles ANDES's equations (about
    20 s the first time, cached after).

    Returns a dict of numpy arrays and numbers:

    * ``t`` (n_t,), seconds, and ``on_grid`` (n_t,), True where t is a multiple of
      ``step_s`` (with ``strict_grid``, all but the event sub-steps);
    * ``bus`` (n_bus,) bus numbers and ``v`` (n_t, n_bus) voltage magnitudes in pu, one
      column per entry of ``bus``; ``v_by_bus`` maps a bus number to its column;
    * ``gen_bus`` (n_gen,) and ``delta_rad`` (n_t, n_gen) rotor angles (q axis, radians,
      synchronous frame); ``delta_by_gen_bus`` maps a generator bus to its column;
    * ``completed`` (the run reached ``horizon_s``), ``pf`` (the power-flow check),
      ``wall_s`` (time of the dynamic run) and ``setup_s`` (reading and setup).
    """
    for name, value in (("fault_start_s", fault_start_s), ("fault_duration_s", fault_duration_s),
                        ("horizon_s", horizon_s), ("step_s", step_s), ("fault_x_pu", fault_x_pu)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    fault_end_s = fault_start_s + fault_duration_s
    if fault_end_s >= horizon_s:
        raise ValueError("the fault must be cleared before the horizon")

    t_setup = time.perf_counter()
    fault = dict(bus=int(fault_bus), tf=float(fault_start_s), tc=float(fault_end_s),
                 xf=float(fault_x_pu), rf=0.0)
    ss = _load(raw_path, dyr_path, numba=numba, fault=fault,
               correct_governor_bases=correct_governor_bases)
    ss.Fault.config.restore = 1 if fault_restore else 0
    pf = _power_flow(ss, tol=1e-12)
    if pf_tol_pu is not None and pf["max_dv_pu"] > pf_tol_pu:
        raise RuntimeError(f"ANDES power flow differs from the stored solution by "
                           f"{pf['max_dv_pu']:.3g} pu")
    if pf_tol_deg is not None and pf["max_dangle_deg"] > pf_tol_deg:
        raise RuntimeError(f"ANDES power flow differs from the stored solution by "
                           f"{pf['max_dangle_deg']:.3g} deg")

    config = ss.TDS.config
    config.method = "trapezoid"
    config.fixt = 1
    config.shrinkt = 0
    config.tstep = float(step_s)
    config.tf = float(horizon_s)
    config.tol = float(newton_tol)
    config.criteria = 1 if stop_on_instability else 0
    config.no_tqdm = 1
    if strict_grid:
        _strict_grid(ss, float(step_s), event_substeps=event_substeps)
    setup_s = time.perf_counter() - t_setup

    logger = logging.getLogger("andes")
    level = logger.level
    logger.setLevel(logging.WARNING)
    t_run = time.perf_counter()
    try:
        ss.TDS.run()
    finally:
        logger.setLevel(level)
    wall_s = time.perf_counter() - t_run

    ts = ss.dae.ts
    t = np.array(ts.t, dtype=float)
    bus = pf["bus"]
    v = np.array(ts.y[:, ss.Bus.v.a], dtype=float)
    gen_bus, columns = [], []
    for model in (ss.GENROU, ss.GENCLS):
        if model.n:
            gen_bus.extend(int(b) for b in model.bus.v)
            columns.append(np.array(ts.x[:, model.delta.a], dtype=float))
    delta = np.hstack(columns) if columns else np.zeros((len(t), 0))
    order = np.argsort(gen_bus, kind="stable")
    gen_bus_arr = np.array(gen_bus, dtype=np.int64)[order]
    delta = delta[:, order]
    completed = bool(len(t) and t[-1] >= horizon_s - 1e-9 and not ss.TDS.busted)
    steps = t / step_s
    return {
        "t": t,
        "on_grid": np.abs(steps - np.round(steps)) < 1e-6,
        "bus": bus,
        "v": v,
        "v_by_bus": {int(b): v[:, k] for k, b in enumerate(bus)},
        "gen_bus": gen_bus_arr,
        "delta_rad": delta,
        "delta_by_gen_bus": {int(b): delta[:, k] for k, b in enumerate(gen_bus_arr)},
        "completed": completed,
        "pf": pf,
        "wall_s": wall_s,
        "setup_s": setup_s,
        "andes_version": _import_andes().__version__,
    }


def _strict_grid(ss, step_s: float, *, event_substeps: bool) -> None:
    """Make ANDES's fixed step really fixed: every multiple of ``step_s`` is a step.

    Replaces, on this System only, ``TDS.calc_h``: the next time is the next multiple of
    ``step_s``, or the next event time (or horizon) if that comes first, so the niter
    heuristic can no longer shrink the step and an event sub-step no longer shifts the
    grid. ANDES's own ``calc_h`` still runs first, for its bookkeeping and its failure
    flag. Without ``event_substeps`` ``store_switch_times`` is replaced too, dropping the
    extra event points at t -/+ 1e-4 s.
    """
    system = ss
    tds = ss.TDS
    store = system.store_switch_times
    calc_h = tds.calc_h

    def store_switch_times(models, eps=1e-4):  # noqa: ARG001 - ANDES's signature
        return store(models, eps=0.0)

    def strict_calc_h(resume=False):
        h = calc_h(resume=resume)
        if tds.busted or h <= 0.0:
            return h
        t = float(system.dae.t)
        k = math.floor(t / step_s + 1e-6)  # the grid point at (or just below) t
        h = (k + 1) * step_s - t
        h = max(min(h, tds.config.tf - t), 0.0)
        if tds._switch_idx < system.n_switches:
            t_switch = float(system.switch_times[tds._switch_idx])
            if t + h > t_switch:
                h = t_switch - t
        tds.deltat = step_s
        tds.h = h
        return h

    if not event_substeps:
        system.store_switch_times = store_switch_times
    tds.calc_h = strict_calc_h
