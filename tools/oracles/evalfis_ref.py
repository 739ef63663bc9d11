#!/usr/bin/env python3
"""An independent evalfis (MATLAB Fuzzy Logic Toolbox semantics) in numpy: the oracle for plcrt's
.fis reader and evaluator on real MATLAB files.

It shares no code with plcrt: its own .fis parser and its own membership functions, written from
the MATLAB documentation of trimf, trapmf, gaussmf, gauss2mf, gbellmf, sigmf, dsigmf, psigmf, smf,
zmf, pimf, evalfis and defuzz:
  - firing strength: AND (min|prod) or OR (max|probor) over the clauses of a rule, index 0 = don't
    care, a negative index = NOT (1 - mu); times the rule weight;
  - Mamdani: the output range sampled at N points (linspace, N = 101 = evalfis' NumSamplePoints
    default); each rule's consequent term (1 - mu for a NOT consequent) clipped (min) or scaled
    (prod) by its strength; aggregated over the rules by max, sum or probor; defuzzified with
    defuzz.m's discrete formulas (centroid sum(x mu)/sum(mu); bisector the first sample where the
    running sum reaches half; mom the mean of the maximisers; som/lom the maximiser of smallest /
    largest absolute value);
  - Sugeno: sum(w z)/sum(w) (wtaver) or sum(w z) (wtsum) over constant or linear consequents;
  - no rule fired (zero total): the midpoint of the output range (evalfis warns).

Usage (how tests/fuzzy/data/realfis_expected.tsv was made):
    /usr/bin/python3 tools/oracles/evalfis_ref.py ../shared/realfis > tests/fuzzy/data/realfis_expected.tsv
Each file gets its inputs' lower and upper corners, the centre and 17 uniform random points
(numpy default_rng(seed = 20261216 + file index)) inside the input ranges. Output lines:
    <file>\t<row>\t<inputs, space separated>\t<outputs, space separated>
numbers in repr form (shortest round trip).
"""
import os
import re
import sys

import numpy as np
from itertools import accumulate

N_SAMPLES = 101


def parse_fis(text):
    if text.startswith('\ufeff'):
        text = text[1:]
    fis = {'inputs': [], 'outputs': [], 'rules': [], 'sys': {}}
    sec = None
    cur = None
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith('%') or line.startswith('#'):
            continue
        if line.startswith('['):
            name = line[1:line.index(']')]
            if name == 'System':
                sec = 'sys'
            elif name == 'Rules':
                sec = 'rules'
            elif name.startswith('Input'):
                sec = 'var'
                cur = {'mfs': []}
                fis['inputs'].append(cur)
            elif name.startswith('Output'):
                sec = 'var'
                cur = {'mfs': []}
                fis['outputs'].append(cur)
            continue
        if sec == 'rules':
            m = re.match(r'^([-\d\s.]*),([-\d\s.]*)\(([^)]*)\)\s*:\s*(\d+)', line)
            ante = [int(float(v)) for v in m.group(1).split()]
            cons = [int(float(v)) for v in m.group(2).split()]
            fis['rules'].append((ante, cons, float(m.group(3)), int(m.group(4))))
            continue
        key, _, val = line.partition('=')
        key = key.strip()
        val = val.strip()
        if sec == 'sys':
            fis['sys'][key] = val.strip("'")
        elif sec == 'var':
            if key == 'Name':
                cur['name'] = val.strip("'")
            elif key == 'Range':
                cur['range'] = [float(v) for v in val.strip('[]').replace(',', ' ').split()]
            elif key.startswith('MF'):
                m = re.match(r"^'(.*)':'(\w+)',\s*\[([^\]]*)\]", val)
                cur['mfs'].append((m.group(2), [float(v) for v in m.group(3).replace(',', ' ').split()]))
    return fis


# Membership functions, from the MATLAB reference pages.
def trimf(x, p):
    a, b, c = p
    y = np.zeros_like(x)
    if a != b:
        i = (a < x) & (x < b)
        y[i] = (x[i] - a) / (b - a)
    if b != c:
        i = (b < x) & (x < c)
        y[i] = (c - x[i]) / (c - b)
    y[x == b] = 1.0
    return y


def trapmf(x, p):
    a, b, c, d = p
    y1 = np.zeros_like(x)
    y2 = np.zeros_like(x)
    y1[x >= b] = 1.0
    if a != b:
        i = (a <= x) & (x < b)
        y1[i] = (x[i] - a) / (b - a)
    y2[x <= c] = 1.0
    if c != d:
        i = (c < x) & (x <= d)
        y2[i] = (d - x[i]) / (d - c)
    return np.minimum(y1, y2)


def gaussmf(x, p):
    s, c = p
    return np.exp(-(x - c) ** 2 / (2 * s * s))


def gauss2mf(x, p):
    s1, c1, s2, c2 = p
    y = np.ones_like(x)
    i = x <= c1
    y[i] = gaussmf(x[i], (s1, c1))
    j = x >= c2
    y[j] = y[j] * gaussmf(x[j], (s2, c2))
    return y


def gbellmf(x, p):
    a, b, c = p
    return 1.0 / (1.0 + np.abs((x - c) / a) ** (2 * b))


def sigmf(x, p):
    a, c = p
    return 1.0 / (1.0 + np.exp(-a * (x - c)))


def smf(x, p):
    a, b = p
    y = np.zeros_like(x)
    if a >= b:
        y[x >= (a + b) / 2] = 1.0
        return y
    y[x >= b] = 1.0
    i = (a < x) & (x <= (a + b) / 2)
    y[i] = 2 * ((x[i] - a) / (b - a)) ** 2
    i = ((a + b) / 2 < x) & (x < b)
    y[i] = 1 - 2 * ((x[i] - b) / (b - a)) ** 2
    return y


def zmf(x, p):
    a, b = p
    y = np.zeros_like(x)
    if a >= b:
        y[x <= (a + b) / 2] = 1.0
        return y
    y[x <= a] = 1.0
    i = (a < x) & (x <= (a + b) / 2)
    y[i] = 1 - 2 * ((x[i] - a) / (b - a)) ** 2
    i = ((a + b) / 2 < x) & (x < b)
    y[i] = 2 * ((x[i] - b) / (b - a)) ** 2
    return y


MFS = {
    'trimf': trimf, 'trapmf': trapmf, 'gaussmf': gaussmf, 'gauss2mf': gauss2mf, 'gbellmf': gbellmf,
    'sigmf': sigmf,
    'dsigmf': lambda x, p: np.abs(sigmf(x, p[0:2]) - sigmf(x, p[2:4])),
    'psigmf': lambda x, p: sigmf(x, p[0:2]) * sigmf(x, p[2:4]),
    'smf': smf, 'zmf': zmf,
    'pimf': lambda x, p: smf(x, p[0:2]) * zmf(x, p[2:4]),
}


def mu(mf, x):
    name, p = mf
    return MFS[name](np.atleast_1d(np.asarray(x, dtype=float)), p)


def evalfis(fis, xin):
    s = fis['sys']
    and_prod = s.get('AndMethod') == 'prod'
    or_probor = s.get('OrMethod') == 'probor'
    sugeno = s.get('Type', 'mamdani') == 'sugeno'
    # Fuzzify and fire.
    w = []
    for ante, cons, weight, conn in fis['rules']:
        vals = []
        for i, k in enumerate(ante):
            if k == 0:
                continue
            m = mu(fis['inputs'][i]['mfs'][abs(k) - 1], xin[i])[0]
            vals.append(1.0 - m if k < 0 else m)
        if conn == 1:
            f = 1.0
            for v in vals:
                f = f * v if and_prod else min(f, v)
        else:
            f = 0.0
            for v in vals:
                f = f + v - f * v if or_probor else max(f, v)
        w.append(weight * f)
    out = []
    for o, var in enumerate(fis['outputs']):
        lo, hi = var['range']
        mid = 0.5 * (lo + hi)
        if sugeno:
            num = den = 0.0
            for r, (ante, cons, weight, conn) in enumerate(fis['rules']):
                k = cons[o]
                if k == 0:
                    continue
                name, p = var['mfs'][k - 1]
                z = p[0] if name == 'constant' else float(np.dot(p[:-1], xin)) + p[-1]
                num += w[r] * z
                den += w[r]
            if den == 0.0:
                out.append(mid)
            else:
                out.append(num / den if s.get('DefuzzMethod') == 'wtaver' else num)
            continue
        x = np.linspace(lo, hi, N_SAMPLES)
        agg = np.zeros(N_SAMPLES)
        for r, (ante, cons, weight, conn) in enumerate(fis['rules']):
            k = cons[o]
            if k == 0:
                continue
            m = mu(var['mfs'][abs(k) - 1], x)
            if k < 0:
                m = 1.0 - m
            imp = w[r] * m if s.get('ImpMethod') == 'prod' else np.minimum(w[r], m)
            a = s.get('AggMethod', 'max')
            if a == 'max':
                agg = np.maximum(agg, imp)
            elif a == 'sum':
                agg = agg + imp
            else:
                agg = agg + imp - agg * imp
        # Sequential sums, as evalfis' compiled loops add (numpy's sum is pairwise: a running sum
        # that reaches exactly half of it, a bisector tie, would then depend on the order).
        run = np.array(list(accumulate(agg)))
        total = run[-1]
        if total == 0.0:
            out.append(mid)
            continue
        d = s.get('DefuzzMethod', 'centroid')
        if d == 'centroid':
            out.append(float(list(accumulate(x * agg))[-1] / total))
        elif d == 'bisector':
            out.append(float(x[np.nonzero(run >= total / 2)[0][0]]))
        else:
            xm = x[agg == agg.max()]
            if d == 'mom':
                out.append(float(xm.mean()))
            elif d == 'som':
                out.append(float(xm[np.argmin(np.abs(xm))]))
            else:
                out.append(float(xm[np.argmax(np.abs(xm))]))
    return out


def main():
    folder = sys.argv[1]
    files = sorted(f for f in os.listdir(folder) if f.endswith('.fis'))
    for idx, name in enumerate(files):
        with open(os.path.join(folder, name), encoding='utf-8', errors='replace') as fh:
            fis = parse_fis(fh.read())
        rng = np.random.default_rng(20261216 + idx)
        lo = np.array([v['range'][0] for v in fis['inputs']])
        hi = np.array([v['range'][1] for v in fis['inputs']])
        rows = [lo, hi, 0.5 * (lo + hi)] + [lo + (hi - lo) * rng.random(len(lo)) for _ in range(17)]
        for k, xin in enumerate(rows):
            y = evalfis(fis, [float(v) for v in xin])
            print('%s\t%d\t%s\t%s' % (name, k, ' '.join(repr(float(v)) for v in xin),
                                      ' '.join(repr(float(v)) for v in y)))


if __name__ == '__main__':
    main()
