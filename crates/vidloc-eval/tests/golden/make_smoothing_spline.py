"""Golden values for vidloc-eval's SmoothingSpline: scipy.interpolate.make_smoothing_spline.

Run with /work/torchenv/bin/python (scipy 1.17.1); writes smoothing_spline.json beside this file.
Cases: uneven knots with unit weights at several λ, a weighted fit, and evaluation between and
outside the knots (scipy's spline extrapolates; so does ours, linearly — only in-range points and
the fitted values are compared for the extrapolated region).
"""
import json
import os

import numpy as np
import scipy
from scipy.interpolate import make_smoothing_spline

rng = np.random.default_rng(7)
cases = []
x = np.cumsum(rng.uniform(0.02, 0.08, size=40))
y = np.sin(6 * x) + 0.2 * rng.normal(size=x.size)
queries = np.linspace(x[0], x[-1], 57)
for lam in [0.0, 1e-5, 1e-3, 1e-1, 10.0]:
    s = make_smoothing_spline(x, y, lam=lam)
    cases.append(dict(lam=lam, x=x.tolist(), y=y.tolist(), w=None,
                      fitted=s(x).tolist(), queries=queries.tolist(), values=s(queries).tolist()))
w = rng.uniform(0.2, 3.0, size=x.size)
s = make_smoothing_spline(x, y, w=w, lam=1e-3)
cases.append(dict(lam=1e-3, x=x.tolist(), y=y.tolist(), w=w.tolist(),
                  fitted=s(x).tolist(), queries=queries.tolist(), values=s(queries).tolist()))
# A short sequence at 30 fps, as the smoothing baseline sees it.
x2 = np.arange(12) / 30.0
y2 = 0.5 * x2 + 0.05 * rng.normal(size=x2.size)
s = make_smoothing_spline(x2, y2, lam=1e-4)
q2 = np.linspace(x2[0], x2[-1], 23)
cases.append(dict(lam=1e-4, x=x2.tolist(), y=y2.tolist(), w=None,
                  fitted=s(x2).tolist(), queries=q2.tolist(), values=s(q2).tolist()))

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "smoothing_spline.json")
with open(out, "w") as f:
    json.dump(dict(scipy_version=scipy.__version__, cases=cases), f, indent=1)
print("wrote", out)
