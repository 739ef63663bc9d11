#!/usr/bin/python3
"""Reference coefficients for filter.butterworth (tests/adaptive/butterworth_test.cpp).

Run with Debian's python3-scipy:  /usr/bin/python3 tools/oracles/butterworth_ref.py > tests/data/butterworth_ref.csv
Each case writes three rows: "<order>,<fc_hz>,<fs_hz>,b,<coefficients>", "...,a,<coefficients>"
(scipy.signal.butter, digital, fs given, so the bilinear transform is prewarped at fc) and
"...,impulse,<first 64 samples of the impulse response>" (scipy.signal.sosfilt).
"""
import numpy as np
import scipy
from scipy import signal

CASES = [(1, 10.0, 1000.0), (2, 10.0, 1000.0), (3, 10.0, 1000.0), (3, 50.0, 1000.0), (4, 100.0, 1000.0),
         (5, 200.0, 1000.0), (6, 5.0, 1000.0), (8, 120.0, 1000.0), (3, 3.0, 100.0), (2, 400.0, 1000.0)]

print(f"# scipy {scipy.__version__}, numpy {np.__version__}; order,fc_hz,fs_hz,kind,values...")
for n, fc, fs in CASES:
    b, a = signal.butter(n, fc, btype="low", analog=False, output="ba", fs=fs)
    sos = signal.butter(n, fc, btype="low", analog=False, output="sos", fs=fs)
    imp = np.zeros(64)
    imp[0] = 1.0
    h = signal.sosfilt(sos, imp)
    for kind, vals in (("b", b), ("a", a), ("impulse", h)):
        print(f"{n},{fc!r},{fs!r},{kind}," + ",".join(repr(float(v)) for v in vals))
