"""Newton-Raphson AC power flow in polar form; PV generators without reactive limits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from safeshed.case.network import PQ, PV, SWING, Network
from safeshed.case.ybus import build_ybus
from safeshed.errors import InputError


@dataclass(frozen=True)
class PowerFlowResult:
    v: np.ndarray  # complex bus voltages, system per unit
    iterations: int
    max_mismatch_pu: float
    s_injection_pu: np.ndarray  # net complex injection at each bus
    gen_p_mw: np.ndarray
    gen_q_mvar: np.ndarray

    @property
    def v_pu(self) -> np.ndarray:
        return np.abs(self.v)

    @property
    def angle_deg(self) -> np.ndarray:
        return np.degrees(np.angle(self.v))


def bus_load_pu(net: Network) -> np.ndarray:
    load = np.zeros(net.n_bus, dtype=complex)
    np.add.at(load, net.load_bus, (net.load_p_mw + 1j * net.load_q_mvar) / net.base_mva)
    return load


def solve_power_flow(
    net: Network, *, tolerance_pu: float, max_iterations: int, source: str = "case"
) -> PowerFlowResult:
    """Solve from a flat start (1 pu, 0 deg; set-points at PV and swing buses).

    Converged when the largest active or reactive mismatch is below ``tolerance_pu``.
    Raises InputError naming the worst buses when it does not converge.
    """
    ybus = build_ybus(net)
    load = bus_load_pu(net)
    p_gen = np.zeros(net.n_bus)
    np.add.at(p_gen, net.gen_bus, net.gen_p_mw / net.base_mva)
    s_spec = p_gen - load

    pv = np.flatnonzero(net.bus_type == PV)
    pq = np.flatnonzero(net.bus_type == PQ)
    pvpq = np.concatenate([pv, pq])
    vm = np.ones(net.n_bus)
    vm[net.gen_bus] = net.gen_v_set_pu
    va = np.zeros(net.n_bus)
    v = vm * np.exp(1j * va)

    def mismatch(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        mis = v * np.conj(ybus @ v) - s_spec
        return mis, np.concatenate([mis[pvpq].real, mis[pq].imag])

    mis, f = mismatch(v)
    for iteration in range(max_iterations + 1):
        worst = float(np.max(np.abs(f))) if len(f) else 0.0
        if worst < tolerance_pu:
            break
        if iteration == max_iterations or not np.isfinite(worst):
            order = np.argsort(-np.abs(mis))[:3]
            worst_buses = ", ".join(f"{int(net.bus[i])} ({abs(mis[i]):.3g} pu)" for i in order)
            raise InputError(
                f"the power flow did not converge in {max_iterations} Newton iterations "
                f"(largest mismatch {worst:.3g} pu; worst buses {worst_buses})",
                file=source,
            )
        i_bus = ybus @ v
        diag_v = sp.diags(v)
        diag_i = sp.diags(i_bus)
        diag_vnorm = sp.diags(v / np.abs(v))
        ds_dvm = diag_v @ np.conj(ybus @ diag_vnorm) + np.conj(diag_i) @ diag_vnorm
        ds_dva = 1j * diag_v @ np.conj(diag_i - ybus @ diag_v)
        jac = sp.bmat(
            [
                [ds_dva[pvpq][:, pvpq].real, ds_dvm[pvpq][:, pq].real],
                [ds_dva[pq][:, pvpq].imag, ds_dvm[pq][:, pq].imag],
            ],
            format="csc",
        )
        dx = spla.spsolve(jac, -f)
        va[pvpq] += dx[: len(pvpq)]
        vm[pq] += dx[len(pvpq):]
        v = vm * np.exp(1j * va)
        mis, f = mismatch(v)

    s_inj = v * np.conj(ybus @ v)
    s_gen_bus = s_inj + load
    gen_p = net.gen_p_mw.copy()
    swing_gen = net.bus_type[net.gen_bus] == SWING
    gen_p[swing_gen] = s_gen_bus[net.gen_bus[swing_gen]].real * net.base_mva
    gen_q = s_gen_bus[net.gen_bus].imag * net.base_mva
    return PowerFlowResult(
        v=v,
        iterations=iteration,
        max_mismatch_pu=worst,
        s_injection_pu=s_inj,
        gen_p_mw=gen_p,
        gen_q_mvar=gen_q,
    )
