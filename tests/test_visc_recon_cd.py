"""The proposed recon_cd viscosity: no dissipation of linear flow, conservation,
a shock tube as good as MG83, and the switch raising alpha only at the shock."""
import numpy as np

from conftest import run_scene
from test_visc_rosswog15 import _av_heating_in_linear_compression


def test_linear_compression_is_not_dissipated(ti_cpu):
    # alpha is 1..2 here, but Phi_ab = 1 makes every reconstructed jump vanish
    ref = _av_heating_in_linear_compression("mg83")
    heat = _av_heating_in_linear_compression("recon_cd")
    inner = slice(4, -4)
    assert ref[inner].min() > 0.005
    assert np.abs(heat[inner]).max() < 1e-12 * ref.max()
    switched = _av_heating_in_linear_compression("recon_cd", alpha_min=0.0, pair_form="signal")
    assert np.abs(switched[inner]).max() < 1e-12 * ref.max()


def test_sod_conserves_and_matches_mg83(ti_cpu):
    mg = run_scene("sod", n=100).record
    rc = run_scene("sod", n=100, viscosity="recon_cd")
    rec = rc.record
    assert abs(rec["conservation"]["energy_rel"]) < 1e-3         # frozen ends: as mg83
    assert abs(mg["conservation"]["energy_rel"]) < 1e-3
    # measured n = 100: recon_cd L1_rho 1.21e-2, mg83 1.29e-2
    assert rec["metrics"]["L1_rho"] < 1.05 * mg["metrics"]["L1_rho"]
    # alpha: at the floor (1) in the undisturbed gas, raised towards alpha_max at the shock
    a = rc.sim.arrays()
    alpha, x = a["alpha"], a["x"][:, 0]
    assert alpha.min() >= 1.0 - 1e-12 and alpha.max() <= 2.0 + 1e-12
    x_shock = 0.5 + 1.7522 * 0.2                   # 0.85; the contact is at 0.69
    shocked = (x > 0.6) & (x < x_shock + 0.05)
    ahead = (x > x_shock + 0.1) & (a["frozen"] == 0)
    assert alpha[shocked].max() > 1.2               # measured 1.30 (n = 100: a coarse shock)
    assert np.all(alpha[ahead] < 1.0 + 1e-6) and np.all(alpha[x < 0.2] < 1.0 + 1e-6)
