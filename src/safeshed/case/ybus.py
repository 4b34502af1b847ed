"""Bus admittance matrix and branch flows (pi branches, off-nominal ratio at the from side)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from safeshed.case.network import SWING, Network
from safeshed.errors import InputError


def branch_admittances(net: Network) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The 2x2 admittances (Yff, Yft, Ytf, Ytt) of every branch, system per unit.

    The ideal transformer of ratio t sits at the from side (PSS/E WINDV1 with WINDV2 = 1,
    and the MATPOWER convention), with the series impedance and charging on the to side.
    """
    ys = 1.0 / (net.branch_r_pu + 1j * net.branch_x_pu)
    ytt = ys + 0.5j * net.branch_b_pu
    tap = net.branch_ratio_pu
    return ytt / tap**2, -ys / tap, -ys / tap, ytt


def build_ybus(net: Network) -> sp.csr_matrix:
    yff, yft, ytf, ytt = branch_admittances(net)
    f, t, n = net.branch_from, net.branch_to, net.n_bus
    rows = np.concatenate([f, f, t, t])
    cols = np.concatenate([f, t, f, t])
    data = np.concatenate([yff, yft, ytf, ytt])
    return sp.csr_matrix((data, (rows, cols)), shape=(n, n))


def branch_flows(net: Network, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Complex power entering each branch at its from and to ends, system per unit."""
    yff, yft, ytf, ytt = branch_admittances(net)
    vf, vt = v[net.branch_from], v[net.branch_to]
    s_from = vf * np.conj(yff * vf + yft * vt)
    s_to = vt * np.conj(ytf * vf + ytt * vt)
    return s_from, s_to


def check_connected(net: Network, source: str) -> None:
    """Every bus must be connected to the swing bus through in-service branches."""
    n = net.n_bus
    graph = sp.csr_matrix(
        (np.ones(len(net.branch_from)), (net.branch_from, net.branch_to)), shape=(n, n)
    )
    count, label = connected_components(graph, directed=False)
    if count == 1:
        return
    swing_label = label[np.flatnonzero(net.bus_type == SWING)[0]]
    islands = []
    for island in range(count):
        if island != swing_label:
            islands.append(sorted(int(b) for b in net.bus[label == island]))
    raise InputError(
        f"the network is islanded: buses {islands} are not connected to the swing bus "
        f"{int(net.bus[net.bus_type == SWING][0])}",
        file=source,
    )
