import time, sys
import numpy as np, pputils
from bench.run import Q0, cases
from bench import baselines
from pputils.simulation import ATOL, ATOL_POS, prepare
def med(fn, n=7):
    ts=[]
    for _ in range(n):
        t=time.perf_counter(); fn(); ts.append(time.perf_counter()-t)
    return 1e3*sorted(ts)[n//2]
only = sys.argv[1:] 
for key, ref in cases():
    if only and key not in only: continue
    res = pputils.simulate(key, Q0, reference=ref)
    a = med(lambda: pputils.simulate(key, Q0, reference=ref))
    method, rtol, atol = res.extra["method"], res.extra["rtol"], res.extra["atol"]
    s = prepare(key, Q0, reference=ref)
    av = np.full(s.y0.shape, atol); av[:2] = min(ATOL_POS, atol)
    b = med(lambda: baselines.run_solve_ivp(s, res.t, method, rtol, av))
    print(f"{key:6s} {str(ref):10s} {method:7s} simulate {a:7.1f}  solve_ivp {b:7.1f}  ratio {a/b:5.2f} steps {res.extra['n_steps']}")
