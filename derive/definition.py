"""What a derived model is, without SymPy: the link-count range, the flat
parameter and load orders, and the canonical model definition whose sha256
names a derivation (the manifest, the emitted code and the model-library
cache all carry it).  Importing this module is cheap, so the cache of
robodolphin.models can check a library without importing SymPy.
"""

from __future__ import annotations

import hashlib

MIN_LINKS = 2
MAX_LINKS = 12


def param_names(n_links: int) -> list[str]:
    """Flat parameter order shared by the emitted C++ and the core: per link
    [m, L, I, c, h], then the added mass per unit length of every link, ma1..maN
    (kg/m; 0 turns it off).  The head's c and h are placeholders (G_1 = H_1 = O_1)."""
    names = []
    for i in range(1, n_links + 1):
        names += [f"m{i}", f"L{i}", f"I{i}", f"c{i}", f"h{i}"]
    return names + [f"ma{i}" for i in range(1, n_links + 1)]


def load_names(n_links: int) -> list[str]:
    names = []
    for i in range(1, n_links + 1):
        names += [f"R{i}x", f"R{i}y", f"T{i}"]
    names += [f"tau{k}" for k in range(1, n_links)]
    return names


def model_definition(n_links: int) -> str:
    """Canonical text of what the derivation depends on; its hash goes into
    the manifest so a stale generated/ directory can be detected."""
    return (
        "robodolphin planar chain v2\n"
        f"links={n_links}\n"
        "q=x,y,theta_1..theta_N (relative); u=xdot,ydot,phidot_1..phidot_N (absolute)\n"
        "O1=head mass centre; nose=O1+L1/2 e1; J1=O1-L1/2 e1; Jk=J(k-1)-Lk ek\n"
        "Gi=J(i-1)-ci Li ei; Hi=J(i-1)-hi Li ei (i>=2); G1=H1=O1\n"
        f"params={','.join(param_names(n_links))}\n"
        f"loads={','.join(load_names(n_links))}\n"
        "tau_k: on link k+1 (+), on link k (-)\n"
        "added mass: Ci=O1 (head), Ci=J(i-1)-Li/2 ei; fluid KE = sum 1/2 mai Li (v_Ci.ni)^2 "
        "+ 1/2 mai Li^3/12 phidot_i^2; emitted apart (added_mass, added_mass_sc)\n"
    )


def definition_hash(n_links: int) -> str:
    return hashlib.sha256(model_definition(n_links).encode()).hexdigest()
