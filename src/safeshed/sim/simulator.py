"""The simulator's Python face: reset to a fault scenario, advance, shed, simulate.

The stepping loop is compiled (``safeshed.sim.model``, ``network`` and ``integrator``); this
module only sets it up and turns its arrays into named results.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from safeshed.case.artifact import Case
from safeshed.linalg import magnitude
from safeshed.settings.simulation import SimulationSettings
from safeshed.sim import acmotor as am
from safeshed.sim import exciters as ex
from safeshed.sim import integrator as ig
from safeshed.sim import machines as mc
from safeshed.sim import model as md
from safeshed.sim import network as nw
from safeshed.sim.assemble import assemble

_NO_ROWS = (np.zeros((0, 0), dtype=complex), np.zeros((0, 0)), np.zeros((0, 0, 0)))


@dataclass(frozen=True)
class Fault:
    """A three-phase bus fault: applied at ``start_s``, cleared ``duration_s`` later."""

    bus: int
    duration_s: float
    start_s: float = 1.0


@dataclass(frozen=True)
class Trajectory:
    """Every step of a run: bus voltages, machine and motor states, shed fractions."""

    t_s: np.ndarray
    bus: np.ndarray
    v: np.ndarray  # complex bus voltages [step, bus]
    machine_bus: np.ndarray
    delta_rad: np.ndarray  # rotor angles [step, machine]
    speed_dev_pu: np.ndarray
    efd_pu: np.ndarray  # field voltage of each GENROU [step, genrou] (constant if unexcited)
    motor_bus: np.ndarray
    motor_state: np.ndarray  # [step, motor record, acmotor.S_*]
    controlled_bus: np.ndarray
    remaining_fraction: np.ndarray  # [step, controlled bus]
    status: str
    steps_taken: int
    lost_synchronism_s: float | None

    @property
    def v_pu(self) -> np.ndarray:
        return magnitude(self.v)

    def v_of(self, bus: int) -> np.ndarray:
        return magnitude(self.v[:, int(np.flatnonzero(self.bus == bus)[0])])


class Simulator:
    """The 39-bus FIDVR case as a compiled dynamic simulation.

    Built once from a case artifact (machine initialisation, network matrices); ``reset``
    restores the t = 0 steady state in microseconds, so one Simulator serves many episodes.
    """

    def __init__(self, case: Case, settings: SimulationSettings):
        self.case = case
        self.settings = settings
        self.model, self.layout = assemble(case, settings)
        nw.machine_injections(self.model)
        if not ig.resolve(self.model):
            raise RuntimeError("the initial network solution failed")
        nw.all_voltages(self.model)
        self.v0_error_pu = float(magnitude(self.model.v - case.v0).max())
        # reset restores the state, so a run never depends on the runs before it
        self._initial = {name: getattr(self.model, name).copy() for name in md.MUTABLE}
        self._ref = md.model_ref(self.model)
        self._fault_steps = (-1, -1)
        self._fault_free: dict[tuple[int, int], tuple[dict[str, np.ndarray], np.ndarray]] = {}
        self._obs_bus = case.network.observed_buses.astype(np.int64)

    @property
    def t_s(self) -> float:
        return self.model.status[md.ST_STEP] * self.settings.step_s

    @property
    def status(self) -> str:
        return md.STATUS_NAMES[int(self.model.status[md.ST_CODE])]

    @property
    def remaining_fraction(self) -> np.ndarray:
        return self.model.ctrl_fon.copy()

    def reset(self, fault: Fault | None) -> None:
        """Back to the steady state at t = 0, with ``fault`` scheduled (None: no fault)."""
        m = self.model
        for name, value in self._initial.items():
            getattr(m, name)[...] = value
        if fault is None or fault.duration_s == 0.0:
            self._fault_steps = (-1, -1)
            return
        start = self.settings.steps(fault.start_s, "fault start_s")
        length = self.settings.steps(fault.duration_s, "fault duration_s")
        m.fault[md.FAULT_Y] = self.settings.fault_admittance_pu
        m.fault[md.FAULT_BUS] = self.case.network.index_of(fault.bus)
        self._fault_steps = (start, start + length)

    def shed(self, fractions: np.ndarray) -> np.ndarray:
        """Shed fractions of the controlled buses' initial loads now; returns the MW shed."""
        fractions = np.asarray(fractions, dtype=float)
        shed_mw = np.zeros(len(self.model.ctrl_bus))
        if np.any(fractions > 0.0):  # entering compiled code costs more than this check
            ig.shed_ref(self._ref, fractions, shed_mw)
        return shed_mw

    def advance(self, n_steps: int, sample_every: int) -> np.ndarray:
        """Take ``n_steps`` steps; |V| of the observed buses every ``sample_every`` steps."""
        first = self.model.status[md.ST_STEP]
        n_rows = (first + n_steps) // sample_every - first // sample_every
        obs = np.full((n_rows, len(self._obs_bus)), np.nan)
        ig.advance_ref(self._ref, n_steps, *self._fault_steps, sample_every, self._obs_bus, obs,
                       *_NO_ROWS)
        return obs

    def advance_fault_free(self, n_steps: int, sample_every: int) -> np.ndarray:
        """``advance(n_steps, sample_every)`` right after ``reset``, for steps that end before
        the fault starts and with nothing shed.

        That segment is the same whatever the fault, so it is simulated once and afterwards
        restored: every array a run changes except the fault's own, which gives the same
        numbers, bit for bit, as simulating it again (a test holds the two equal).
        """
        m = self.model
        fault_on = self._fault_steps[0]
        if m.status[md.ST_STEP] != 0 or not np.array_equal(m.ctrl_fon, self._initial["ctrl_fon"]):
            raise ValueError("advance_fault_free needs a reset simulator with nothing shed")
        if 0 <= fault_on < n_steps:
            raise ValueError(f"advance_fault_free: {n_steps} steps reach the fault at step "
                             f"{fault_on}")
        key = (n_steps, sample_every)
        if key in self._fault_free:
            state, obs = self._fault_free[key]
            for name, value in state.items():
                getattr(m, name)[...] = value
        else:
            obs = self.advance(n_steps, sample_every)
            state = {name: getattr(m, name).copy() for name in md.MUTABLE if name != "fault"}
            self._fault_free[key] = state, obs
        return obs.copy()

    def simulate(self, fault: Fault | None, horizon_s: float | None = None,
                 shed_schedule: dict[int, np.ndarray] | None = None) -> Trajectory:
        """A whole run from reset; ``shed_schedule`` maps a step number to shed fractions."""
        self.reset(fault)
        m = self.model
        n_total = self.settings.steps(horizon_s or self.settings.horizon_s, "horizon_s")
        n_bus = len(m.v)
        v = np.full((n_total + 1, n_bus), np.nan, dtype=complex)
        x = np.full((n_total + 1, len(m.x)), np.nan)
        mo = np.full((n_total + 1, *m.mo_state.shape), np.nan)
        fon = np.full((n_total + 1, len(m.ctrl_bus)), np.nan)
        v[0], x[0], mo[0], fon[0] = m.v, m.x, m.mo_state, m.ctrl_fon
        events = sorted((shed_schedule or {}).items())
        stops = [k for k, _ in events] + [n_total]
        done = 0
        no_obs = np.zeros((0, 0))
        for stop, (_, fractions) in zip(stops, [(0, None)] + events, strict=True):
            if fractions is not None:
                self.shed(fractions)
                v[done], x[done], mo[done] = m.v, m.x, m.mo_state
            n = stop - done
            if n <= 0:
                continue
            taken = ig.advance_ref(self._ref, n, *self._fault_steps, 1, self._obs_bus[:0],
                                   no_obs, v[done + 1:stop + 1], x[done + 1:stop + 1],
                                   mo[done + 1:stop + 1])
            fon[done + 1:stop + 1] = m.ctrl_fon
            done += taken
            if taken < n:
                break
        return self._trajectory(v, x, mo, fon, done)

    def _trajectory(self, v, x, mo, fon, steps) -> Trajectory:
        m, lay = self.model, self.layout
        gr = x[:, m.offsets[md.OFF_GR]:m.offsets[md.OFF_GR + 1]].reshape(len(x), -1,
                                                                         mc.GENROU_N_STATES)
        gc = x[:, m.offsets[md.OFF_GC]:m.offsets[md.OFF_GC + 1]].reshape(len(x), -1,
                                                                         mc.GENCLS_N_STATES)
        xe = x[:, m.offsets[md.OFF_EX]:m.offsets[md.OFF_EX + 1]].reshape(len(x), -1,
                                                                         ex.IEEET1_N_STATES)
        efd = np.tile(m.gr_efd0, (len(x), 1))
        efd[:, m.ex_gen] = xe[:, :, ex.IEEET1_EFD_PU]
        lost = int(m.status[md.ST_SYNC_LOST_STEP])
        n = steps + 1
        mo_state = mo[:n].copy()
        mo_state[:, :, :am.N_CONT] = x[:n, m.offsets[md.OFF_MO]:].reshape(n, -1, am.N_CONT)
        return Trajectory(
            t_s=np.arange(n) * self.settings.step_s,
            bus=lay.bus,
            v=v[:n],
            machine_bus=np.concatenate([lay.genrou_bus, lay.gencls_bus]),
            delta_rad=np.concatenate([gr[:n, :, mc.GENROU_DELTA_RAD],
                                      gc[:n, :, mc.GENCLS_DELTA_RAD]], axis=1),
            speed_dev_pu=np.concatenate([gr[:n, :, mc.GENROU_DW_PU], gc[:n, :, mc.GENCLS_DW_PU]],
                                        axis=1),
            efd_pu=efd[:n],
            motor_bus=lay.motor_bus,
            motor_state=mo_state,
            controlled_bus=lay.controlled_bus,
            remaining_fraction=fon[:n],
            status=self.status,
            steps_taken=steps,
            lost_synchronism_s=None if lost < 0 else lost * self.settings.step_s,
        )
